"""Without the native core the add-on still registers its preferences, which show the import
error and how to build; it registers no engine and prints no traceback. Simulated in a child
Blender by making `import fenestra._core` fail (None in sys.modules)."""
import json

import pytest

from conftest import ROOT, run_blender

pytestmark = pytest.mark.blender

SCRIPT = r"""
import json, sys
sys.path.insert(0, {python_addon!r})
sys.modules["fenestra._core"] = None  # `from . import _core` now raises ImportError
import addon_utils, bpy
module = addon_utils.enable("fenestra", default_set=True)
import fenestra
engines = [c.bl_idname for c in bpy.types.RenderEngine.__subclasses__()
           if getattr(c, "is_registered", False)]
prefs = bpy.context.preferences.addons["fenestra"].preferences

class Layout:  # records what the preferences draw
    def __init__(self, lines): self.lines = lines
    def column(self, **_): return self
    def label(self, text="", icon="NONE"): self.lines.append((text, icon))

lines = []
type(prefs).draw(type("P", (), {{"layout": Layout(lines)}})(), bpy.context)
report = dict(enabled=module is not None, core=fenestra.core_available(),
              error=fenestra.core_import_error(), engines=engines,
              prefs_class=type(prefs).__name__, lines=lines,
              tag_operator=hasattr(bpy.types, "FENESTRA_OT_tag_faces"))
addon_utils.disable("fenestra", default_set=True)
print("REPORT" + json.dumps(report))
"""


def test_missing_core_shows_preferences(tmp_path):
    script = tmp_path / "missing_core.py"
    script.write_text(SCRIPT.format(python_addon=str(ROOT / "python_addon")))
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "3", "--python",
                       str(script)])
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Traceback" not in run.stdout + run.stderr, run.stdout + run.stderr
    line = next(l for l in run.stdout.splitlines() if l.startswith("REPORT"))
    report = json.loads(line[len("REPORT"):])
    assert report["enabled"] and not report["core"]
    assert "fenestra._core" in report["error"]
    assert "FENESTRA" not in report["engines"]
    assert not report["tag_operator"]
    assert report["prefs_class"] == "FenestraPreferences"
    text = "\n".join(t for t, _icon in report["lines"])
    assert report["error"] in text
    assert "tools/setup.sh" in text
    assert report["lines"][0][1] == "ERROR"
    # one plain line on stderr says the same
    assert "tools/setup.sh" in run.stderr and len(run.stderr.strip().splitlines()) == 1


def test_preferences_with_core(addon):
    from fenestra.preferences import status_lines
    ok, lines = status_lines()
    assert ok and lines[0].startswith("Native core loaded")

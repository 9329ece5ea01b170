"""tools/install_blender_addon.sh, run twice (idempotent) for a throw-away HOME: the add-on is
linked into the user add-on directory, enabled and saved in the user preferences."""
import os
import subprocess

import pytest

from conftest import ROOT, run_blender

pytestmark = pytest.mark.blender


def test_install_script(tmp_path):
    env = dict(os.environ, HOME=str(tmp_path))
    env.pop("BLENDER_USER_SCRIPTS", None)
    env.pop("XDG_CONFIG_HOME", None)
    for _ in range(2):
        run = subprocess.run([str(ROOT / "tools" / "install_blender_addon.sh")], env=env,
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stdout + run.stderr
        assert "enabled=True core=True" in run.stdout
    links = list(tmp_path.glob(".config/blender/*/scripts/addons/fenestra"))
    assert len(links) == 1, links
    link = links[0]
    assert link.is_symlink() and link.resolve() == (ROOT / "python_addon" / "fenestra").resolve()
    check = subprocess.run(
        ["blender", "-b", "--python-expr",
         "import addon_utils, bpy; print('STATE', addon_utils.check('fenestra'), "
         "'FENESTRA' in {c.bl_idname for c in bpy.types.RenderEngine.__subclasses__()})"],
        env=env, capture_output=True, text=True, timeout=60)
    assert "STATE (True, True) True" in check.stdout, check.stdout + check.stderr

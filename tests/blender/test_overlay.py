"""The overlays' draw callbacks (tag tint, sensor false colour and its legend) run headless
against recording stand-ins for `gpu`, `gpu_extras.batch` and `blf` (there is no GPU context
in background mode): switched on they draw the tagged faces and the grids, switched off they
touch nothing. The pixels themselves are checked under Xvfb (tests/blender/gui)."""
import sys

import numpy as np
import pytest

import scenes

pytestmark = pytest.mark.blender


class Recorder:
    """Stands in for a module or a GPU object: every call, at any attribute depth, is logged
    as (dotted name, args) and returns another Recorder (or a matrix, or a text size)."""

    def __init__(self, log, name):
        self._log, self._name = log, name

    def __getattr__(self, attr):
        return Recorder(self._log, f"{self._name}.{attr}")

    def __call__(self, *args, **kwargs):
        self._log.append((self._name, args))
        if self._name.endswith("get_projection_matrix"):
            from mathutils import Matrix
            return Matrix.Identity(4)
        if self._name == "blf.dimensions":
            return 60.0, 10.0
        return Recorder(self._log, f"{self._name}()")


@pytest.fixture
def gpu_log(monkeypatch):
    """The calls the overlays make to gpu, gpu_extras.batch.batch_for_shader and blf."""
    log = []
    monkeypatch.setitem(sys.modules, "gpu", Recorder(log, "gpu"))
    monkeypatch.setitem(sys.modules, "gpu_extras.batch", Recorder(log, "gpu_extras.batch"))
    monkeypatch.setitem(sys.modules, "blf", Recorder(log, "blf"))
    return log


def _draw_all():
    from fenestra import overlay
    overlay._draw()
    overlay._draw_lux()
    overlay._draw_lux_legend()


def test_overlays_draw_only_when_switched_on(empty_file, gpu_log, monkeypatch):
    import bpy
    from fenestra import overlay
    from fenestra.engine import store_lux
    scenes.build_blender(empty_file)
    assert store_lux("sensors", np.arange(1.0, 10.0, dtype=np.float32) * 100) is None
    bpy.context.view_layer.update()
    redraws = []
    monkeypatch.setattr(overlay, "_redraw_views", lambda: redraws.append(1))
    wm = bpy.context.window_manager
    assert wm.fenestra_show_tags and wm.fenestra_show_lux  # the defaults

    _draw_all()
    batches = [args[2] for name, args in gpu_log if name == "gpu_extras.batch.batch_for_shader"]
    tint = [b["pos"] for b in batches if "color" not in b]
    lux = [b for b in batches if "color" in b]
    # the tagged window (one quad, two triangles) and the 3 x 3 sensor grid
    assert len(tint) == 1 and tint[0].shape == (6, 3)
    assert np.allclose(tint[0][:, 1], 0.0)  # the window pane, in the south wall (y = 0)
    assert any(name.endswith("uniform_float") and args == ("color", overlay.COLOURS[1])
               for name, args in gpu_log)
    assert len(lux) == 2 and lux[0]["pos"].shape == (9 * 2 * 3, 3)  # the grid, the colour bar
    assert any(name == "blf.draw" and "Illuminance" in args[1] for name, args in gpu_log)
    assert [name for name, drawn in overlay._cache.items() if drawn] == ["window"]

    monkeypatch.setattr(wm, "fenestra_show_tags", False)  # restored after the test
    monkeypatch.setattr(wm, "fenestra_show_lux", False)
    assert len(redraws) == 2 and not overlay._cache and not overlay._lux_cache
    gpu_log.clear()
    _draw_all()
    assert gpu_log == []  # no gpu, blf or batch call at all
    assert not overlay._cache and not overlay._lux_cache  # nor the triangles computed

    monkeypatch.setattr(wm, "fenestra_show_tags", True)  # each toggle on its own
    _draw_all()
    assert any(name.endswith("uniform_float") for name, _args in gpu_log)
    assert not any(name.startswith("blf") for name, _args in gpu_log)

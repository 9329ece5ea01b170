"""The viewport's Ray Entries display (scene.fenestra.viewport_display): the setting, that
switching it redraws without restarting the render, and the heat map and caption it draws.
Headless there is no GPU, so the texture upload is replaced by a recorder here; the drawing
itself is checked in Blender's window under Xvfb (tests/blender/gui)."""
import numpy as np
import pytest

import scenes
from test_viewport import _frame, _wait

pytestmark = pytest.mark.blender


def _engine():
    """The viewport half of the FENESTRA engine without Blender's RenderEngine (which only
    Blender constructs): view_update, _upload and _status as the engine runs them."""
    from fenestra.engine_viewport import ViewportMixin

    class Engine(ViewportMixin):
        def update_stats(self, *_args):
            pass

    return Engine()


@pytest.fixture
def recorded_uploads(monkeypatch):
    """engine_viewport._Texture replaced by a recorder of what would be uploaded."""
    from fenestra import engine_viewport
    uploads = []

    class Texture:
        def __init__(self, rgb, frame, key):
            self.rgb, self.frame, self.key = rgb, frame, key
            uploads.append(self)

    monkeypatch.setattr(engine_viewport, "_Texture", Texture)
    return uploads


def test_display_setting(empty_file):
    prop = empty_file.fenestra.bl_rna.properties["viewport_display"]
    assert [item.identifier for item in prop.enum_items] == ["IMAGE", "RAY_ENTRIES"]
    assert empty_file.fenestra.viewport_display == "IMAGE"


def test_switching_the_display_does_not_restart_the_render(empty_file):
    """The depsgraph update a display switch makes (every Fenestra setting tags the scene) is
    not a scene change for the viewport, so no new export and no new session; a change of
    emission, by contrast, is."""
    import bpy
    from fenestra.engine_viewport import _settings_signature, scene_changed
    scene = scenes.build_blender(empty_file)
    engine = _engine()
    engine.view_update(None, bpy.context.evaluated_depsgraph_get())
    assert engine._fenestra_pending_scene is not None  # the first export
    engine._fenestra_pending_scene = None  # taken by view_draw's rebuild
    state = {"signature": _settings_signature(scene, bpy.context.evaluated_depsgraph_get())}
    seen = []

    def handler(_scene, graph):
        seen.append(scene_changed(graph, state["signature"])[0])
        engine.view_update(None, graph)

    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        for mode in ("RAY_ENTRIES", "IMAGE", "RAY_ENTRIES"):
            seen.clear()
            scene.fenestra.viewport_display = mode
            bpy.context.view_layer.update()
            assert seen and not any(seen), mode
            assert engine._fenestra_pending_scene is None, mode
        scene.fenestra.emission = "adaptive"
        bpy.context.view_layer.update()
        assert engine._fenestra_pending_scene is not None
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
        engine._stop_viewport()


def test_heat_map_is_uploaded_on_a_switch_of_the_running_render(empty_file, recorded_uploads):
    """One render, both displays: the switch uploads the heat map of the same pass (same
    serial, the session untouched: Viridis decoded to linear, since the viewport applies the
    view transform) and puts its legend in the header; back to Image, the image and no
    legend."""
    from fenestra.false_colour import VIRIDIS, srgb_to_linear
    fx_scene, _camera, _sensors = scenes.build_fx()
    settings = scenes.build_blender(empty_file).fenestra
    settings.emission = "portal"  # the tagged window: rays land in part of the view
    settings.viewport_pass_limit = 3
    settings.use_auto_exposure = False
    engine = _engine()
    render = engine._vp()
    try:
        render.rebuild(fx_scene, _frame())
        assert _wait(lambda: render.state == "done")
        snapshot = render.snapshot()
        session = render._session

        engine._upload(render, settings)
        image = recorded_uploads[-1]
        np.testing.assert_array_equal(image.rgb, snapshot.rgb * np.float32(settings.exposure))
        assert "ray entries" not in engine._status(render)

        settings.viewport_display = "RAY_ENTRIES"
        engine._upload(render, settings)
        heat = recorded_uploads[-1]
        assert heat is not image and heat.key[0] == image.key[0] == render.serial
        assert render._session is session and render.state == "done"  # not restarted
        assert render.snapshot().stats["passes"] == 3
        pixels, entries = heat.rgb, snapshot.entries
        assert pixels.shape == (*entries.shape, 3) and pixels.dtype == np.float32
        assert 0.02 < (entries > 0).mean() < 1.0  # rays land in part of the view
        assert np.allclose(pixels[entries == 0], srgb_to_linear(VIRIDIS[0]))
        top = np.percentile(entries[entries > 0], 99.0)
        assert np.allclose(pixels[entries >= top], srgb_to_linear(VIRIDIS[-1]))
        # brighter where more rays enter (the pixels are linear: this is luminance)
        luma = pixels @ np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
        order = np.argsort(entries, axis=None)
        assert np.all(np.diff(luma.ravel()[order]) >= -1e-6)
        status = engine._status(render)
        assert status.startswith("Pass 3 |")
        assert f"{100 * entries.astype(np.float64).sum():.3g}% of rays land in view" in status
        assert f"yellow {top:.2g}+ per ray per pixel" in status

        engine._upload(render, settings)  # nothing new: no upload
        assert recorded_uploads[-1] is heat
        settings.viewport_display = "IMAGE"
        engine._upload(render, settings)
        np.testing.assert_array_equal(recorded_uploads[-1].rgb, image.rgb)
        assert "ray entries" not in engine._status(render)
    finally:
        engine._stop_viewport()


def test_heat_map_of_no_entries_is_dark():
    from fenestra.entry_map import caption, entry_map
    from fenestra.false_colour import VIRIDIS
    m = entry_map(np.zeros((3, 4), dtype=np.float32))
    assert m.top == 0 and m.in_view == 0
    assert np.allclose(m.rgb, VIRIDIS[0])
    assert caption(m).startswith("ray entries: 0% of rays")

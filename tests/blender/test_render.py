"""Rendering: export → fenestra.load_scene → render equals the Python-API build; the engine's
final render in this process (passes, sensors → fenestra_lux, CSV); errors from the core are
reported, not raised."""
import csv
import threading
import time

import numpy as np
import pytest

import fenestra as fx
import scenes

pytestmark = pytest.mark.blender

OPTIONS = dict(seed=3, threads=2, rays_per_pass=1 << 14, emission=scenes.EMISSION)


def render(scene, camera=None, sensors=None, passes=4):
    session = fx.Session(scene, camera=camera, sensors=sensors, **OPTIONS)
    session.run(passes=passes)
    return session


def test_export_load_render_equals_python_api(empty_file, tmp_path):
    import bpy
    scenes.build_blender(empty_file)
    path = tmp_path / "room.fenestra.json"
    assert bpy.ops.fenestra.export_scene(filepath=str(path)) == {"FINISHED"}
    loaded = fx.load_scene(str(path))
    assert loaded.camera is not None and loaded.sensors is not None
    direct, camera, sensors = scenes.build_fx()
    a = render(loaded)  # the scene file's own camera and sensors
    b = render(direct, camera, sensors)
    assert a.stats()["passes"] == b.stats()["passes"] == 4
    la, lb = a.luminance(), b.luminance()
    assert la.shape == (scenes.HEIGHT, scenes.WIDTH) and la.mean() > 0
    np.testing.assert_array_equal(la, lb)  # same scene, seed and threads: bit-identical
    np.testing.assert_array_equal(a.image(), b.image())
    # The scene file rebuilds the CIE sky from its table, which moves the sensors' direct sky
    # sums by a few ulp (~1e-16 relative); the exported scene itself is bit-identical
    # (test_exported_scene_renders_bit_identical).
    np.testing.assert_allclose(a.illuminance(), b.illuminance(), rtol=1e-12)
    assert (a.illuminance() > 0).all()


def test_exported_scene_renders_bit_identical(empty_file):
    import bpy
    from fenestra.export import export_depsgraph
    scenes.build_blender(empty_file)
    exported = export_depsgraph(bpy.context.evaluated_depsgraph_get())
    direct, camera, sensors = scenes.build_fx()
    a = render(exported.scene, exported.camera, exported.sensors)
    b = render(direct, camera, sensors)
    np.testing.assert_array_equal(a.image(), b.image())
    np.testing.assert_array_equal(a.illuminance(), b.illuminance())


def test_engine_render_stores_lux(empty_file):
    """F12 in this process: the sensor grid receives the session's illuminance as the face
    attribute fenestra_lux (the image passes are checked through an EXR in
    test_final_render.py)."""
    import bpy
    scene = scenes.build_blender(empty_file, passes=4, seed=OPTIONS["seed"])
    bpy.ops.render.render()
    direct, camera, sensors = scenes.build_fx()
    b = render(direct, camera, sensors)
    # the lux went to the sensor grid's face attribute
    grid = bpy.data.objects["sensors"]
    attribute = grid.data.attributes["fenestra_lux"]
    assert (attribute.domain, attribute.data_type) == ("FACE", "FLOAT")
    lux = np.empty(len(grid.data.polygons), dtype=np.float32)
    attribute.data.foreach_get("value", lux)
    np.testing.assert_allclose(lux, b.illuminance(), rtol=1e-6)
    assert scene.render.engine == "FENESTRA"


def test_linked_duplicate_grids_are_measured_but_not_stored_on_their_shared_mesh(empty_file):
    """Alt+D: two grids, one mesh. Each has its own sensors, but the mesh holds one result:
    storing both left one grid showing the other's lux. Neither is stored (an older result
    on the mesh is removed), and the export says why; a grid with a mesh of its own still
    gets its result."""
    import bpy
    from fenestra.export import export_depsgraph
    scenes.build_blender(empty_file, passes=2, seed=OPTIONS["seed"])
    grid = bpy.data.objects["sensors"]
    bpy.ops.render.render()  # a result from before the duplicate
    assert "fenestra_lux" in grid.data.attributes
    linked = grid.copy()  # shares grid.data
    linked.location.z += 0.7
    empty_file.collection.objects.link(linked)
    single = grid.copy()
    single.data = grid.data.copy()
    single.location.z += 1.2
    empty_file.collection.objects.link(single)
    exported = export_depsgraph(bpy.context.evaluated_depsgraph_get())
    faces = len(grid.data.polygons)
    assert len(exported.sensors.points) == 3 * faces  # all three measured
    assert [g.object_name for g in exported.sensor_groups] == [single.name]
    assert sorted(exported.unstored_grids) == sorted([grid.name, linked.name])
    assert any("share one mesh" in w and repr(grid.name) in w and repr(linked.name) in w
               for w in exported.warnings), exported.warnings
    bpy.ops.render.render()
    assert "fenestra_lux" not in grid.data.attributes  # the old result is not shown as theirs
    assert "fenestra_lux" in single.data.attributes


def test_lux_of_a_render_job_is_written_by_the_main_thread_timer(empty_file):
    """F12 calls render() and then render_complete (or render_cancel) in Blender's render job
    thread, where Blender data must not change: render() only collects the results, the
    handler only queues them, and the main-thread timer writes them."""
    import bpy
    from fenestra import engine
    handlers = bpy.app.handlers
    assert engine._on_render_end in handlers.render_complete
    assert engine._on_render_end in handlers.render_cancel
    assert bpy.app.timers.is_registered(engine._lux_timer)
    scenes.build_blender(empty_file, passes=2, seed=OPTIONS["seed"])
    grid = bpy.data.objects["sensors"]
    handlers.render_complete.remove(engine._on_render_end)
    try:
        bpy.ops.render.render()
    finally:
        handlers.render_complete.append(engine._on_render_end)
    assert "fenestra_lux" not in grid.data.attributes  # render() wrote nothing
    job = threading.Thread(target=engine._on_render_end)  # the handler, as the job calls it
    job.start()
    job.join()
    assert "fenestra_lux" not in grid.data.attributes  # queued, not written
    assert not engine._ready.empty()
    assert engine._lux_timer() == engine.LUX_TIMER_INTERVAL  # what Blender's timer runs
    assert engine._ready.empty()
    lux = np.empty(len(grid.data.polygons), dtype=np.float32)
    grid.data.attributes["fenestra_lux"].data.foreach_get("value", lux)
    direct, camera, sensors = scenes.build_fx()
    np.testing.assert_allclose(lux, render(direct, camera, sensors, passes=2).illuminance(),
                               rtol=1e-6)


def test_engine_render_ends_the_result_when_publishing_fails(empty_file, monkeypatch, tmp_path):
    """A bug while publishing a pass: the worker is stopped and the result still ended, so the
    pass written before the error is the render (without end_result Blender has no Render
    Result to save); the exception then reaches Blender, which prints it."""
    import bpy
    from exr import read_exr
    from fenestra import engine
    scene = scenes.build_blender(empty_file, passes=0)
    scene.fenestra.time_limit = 60.0
    write_result = engine.FenestraRenderEngine._write_result

    def broken(*args):
        write_result(*args)
        raise RuntimeError("cannot publish")

    monkeypatch.setattr(engine.FenestraRenderEngine, "_write_result", staticmethod(broken))
    start = time.monotonic()
    bpy.ops.render.render()
    assert time.monotonic() - start < 30.0  # not the 60 s budget (a loaded machine: slack)
    assert not any(t.name == "fenestra-session" for t in threading.enumerate())
    settings = scene.render.image_settings
    settings.file_format, settings.exr_codec = "OPEN_EXR_MULTILAYER", "NONE"
    path = tmp_path / "result.exr"
    bpy.data.images["Render Result"].save_render(str(path))
    assert read_exr(path)["ViewLayer.Luminance.X"].mean() > 0


@pytest.fixture
def sessions(monkeypatch):
    """Every Session the add-on builds, as (keyword arguments, session)."""
    from fenestra import _core
    built = []
    build = _core.Session

    def recording(*args, **kwargs):
        built.append((kwargs, build(*args, **kwargs)))
        return built[-1][1]

    monkeypatch.setattr(_core, "Session", recording)
    return built


def test_sensor_csv(empty_file, tmp_path):
    import bpy
    scenes.build_blender(empty_file, passes=2)
    bpy.ops.render.render()
    grid = bpy.data.objects["sensors"]
    bpy.context.view_layer.objects.active = grid
    path = tmp_path / "lux.csv"
    assert bpy.ops.fenestra.export_sensor_csv(filepath=str(path)) == {"FINISHED"}
    with open(path) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 9
    assert rows[0].keys() == {"face", "x", "y", "z", "nx", "ny", "nz", "illuminance_lux"}
    assert float(rows[4]["x"]) == 2.0 and float(rows[4]["y"]) == 2.0 and float(rows[4]["z"]) == 0.75
    assert all(float(r["illuminance_lux"]) > 0 for r in rows)


@pytest.mark.parametrize("emission", ["uniform", "portal", "adaptive", "portal+adaptive"])
def test_every_emission_renders(empty_file, emission):
    """Each strategy of the render panel renders the room (which has a lamp, a tagged window
    and sensors) without an error report."""
    import bpy
    scene = scenes.build_blender(empty_file, passes=2)
    scene.fenestra.emission = emission
    bpy.ops.render.render()
    lux = bpy.data.objects["sensors"].data.attributes["fenestra_lux"].data
    values = np.array([a.value for a in lux])
    assert np.all(np.isfinite(values)) and np.all(values > 0)


@pytest.mark.parametrize("emission", ["portal", "adaptive", "portal+adaptive"])
@pytest.mark.parametrize("use_defensive, fraction, expected",
                         [(False, 0.25, None), (True, 0.25, 0.25), (True, 0.0, 0.0),
                          (True, 1.0, 1.0)])
def test_defensive_reaches_the_session(empty_file, sessions, emission, use_defensive,
                                       fraction, expected):
    """The Emission panel's Defensive setting is what the final render's Session gets:
    unchecked, None (the strategy's own default) whatever the fraction says; checked, the
    fraction, 0 included. With portal emission a fraction of 1 (all rays uniform) shows in the
    useful fraction: about 0.05 (outdoor bounces still aimed at the window), where portal's own
    default keeps it above 0.5 in this room (portal+adaptive falls back to portal, not
    uniform)."""
    import bpy
    from fenestra.engine import session_options
    scene = scenes.build_blender(empty_file, passes=1, rays_per_pass=1 << 12)
    settings = scene.fenestra
    settings.emission = emission
    settings.use_defensive, settings.defensive = use_defensive, fraction
    assert session_options(settings)["defensive"] == expected
    bpy.ops.render.render()
    assert len(sessions) == 1
    kwargs, session = sessions[0]
    assert kwargs["emission"] == emission and session.stats()["emission"] == emission
    if expected is None:
        assert kwargs["defensive"] is None
    else:
        assert kwargs["defensive"] == pytest.approx(expected, abs=1e-7)
    if emission == "portal":
        useful = session.stats()["useful_fraction"]
        assert (useful < 0.2) == (expected == 1.0), useful


def test_guiding_reaches_the_session(empty_file, sessions):
    """The Emission panel's Guide Bounces checkbox is what the final render's Session gets,
    and the guide learns during the render."""
    import bpy
    scene = scenes.build_blender(empty_file, passes=3, rays_per_pass=1 << 14)
    scene.fenestra.emission = "adaptive"
    scene.fenestra.guiding = True
    bpy.ops.render.render()
    assert len(sessions) == 1
    kwargs, session = sessions[0]
    assert kwargs["guiding"] is True
    assert session.stats()["emission_state"]["guide_cells_with_data"] > 0


def test_learned_roulette_reaches_the_session(empty_file, sessions):
    """The Emission panel's Learned Roulette checkbox is what the final render's Session gets:
    on by default, and off when unticked."""
    import bpy
    scene = scenes.build_blender(empty_file, passes=3, rays_per_pass=1 << 14)
    bpy.ops.render.render()
    scene.fenestra.learned_roulette = False
    bpy.ops.render.render()
    assert [kwargs["learned_roulette"] for kwargs, _ in sessions] == [True, False]
    assert "roulette_slots_learned" in sessions[0][1].stats()["emission_state"]
    assert "roulette_slots_learned" not in sessions[1][1].stats()["emission_state"]


def test_aim_at_glass_reaches_the_session(empty_file, sessions):
    """The Emission panel's Aim at Glass checkbox is what the final render's Session gets: on
    by default, and off when unticked."""
    import bpy
    scene = scenes.build_blender(empty_file, passes=1, rays_per_pass=1 << 12)
    bpy.ops.render.render()
    scene.fenestra.aim_at_glass = False
    bpy.ops.render.render()
    assert [kwargs["aim_at_glass"] for kwargs, _ in sessions] == [True, False]


def test_no_camera_is_reported(empty_file):
    import bpy
    scene = scenes.build_blender(empty_file, passes=1)
    scene.camera = None
    with pytest.raises(RuntimeError, match="no camera"):
        bpy.ops.render.render()

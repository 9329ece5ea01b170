"""The viewport render without a window: the pinhole camera of a 3D view, the background render
(restart on a new view, rebuild on a new scene, budgets, errors, teardown), which depsgraph
updates restart it, and the sensor-grid false-colour overlay's data. The drawing itself is
tested under Xvfb (tests/blender/gui)."""
import math
import threading
import time

import numpy as np
import pytest

import scenes

pytestmark = pytest.mark.blender


def perspective(fov_x_deg, width, height, shift_x=0.0, shift_y=0.0, near=0.1, far=100.0):
    """An OpenGL projection like Blender's window_matrix, with an off-centre shift in NDC."""
    tx = math.tan(math.radians(fov_x_deg) / 2)
    ty = tx * height / width
    p = np.zeros((4, 4))
    p[0, 0], p[1, 1] = 1 / tx, 1 / ty
    p[0, 2], p[1, 2] = shift_x, shift_y
    p[2, 2], p[2, 3] = -(far + near) / (far - near), -2 * far * near / (far - near)
    p[3, 2] = -1
    return p


def look_at_view(position, target, up=(0, 0, 1)):
    """World -> view matrix (camera looking down -Z, Y up)."""
    position, target, up = (np.asarray(v, dtype=np.float64) for v in (position, target, up))
    forward = target - position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    inverse = np.eye(4)
    inverse[:3, 0], inverse[:3, 1], inverse[:3, 2], inverse[:3, 3] = right, true_up, -forward, position
    return np.linalg.inv(inverse)


def region_pixel(view, proj, point, width, height):
    clip = proj @ view @ np.append(point, 1.0)
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * width, (ndc[1] + 1) / 2 * height


def film_pixel(frame, point):
    """Where the core's camera of `frame` puts a world point: continuous film coordinates
    (x right, y down), as Camera::project does."""
    position, look_at, up = (np.asarray(v) for v in (frame.position, frame.look_at, frame.up))
    forward = look_at - position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    d = np.asarray(point) - position
    z = d @ forward
    tx = math.tan(math.radians(frame.fov) / 2)
    ty = tx * frame.height / frame.width
    return ((d @ right / z / tx + 1) * 0.5 * frame.width,
            (d @ down / z / ty + 1) * 0.5 * frame.height)


@pytest.mark.parametrize("shift", [(0.0, 0.0), (0.3, -0.2), (-0.5, 0.4)])
@pytest.mark.parametrize("scale", [1.0, 0.5, 0.25])
def test_view_frame_maps_points_like_the_view(shift, scale):
    """A world point lands on the same region pixel through Blender's matrices as through the
    core camera of the frame and the film rectangle drawn into the region."""
    from fenestra.viewport import view_frame
    w, h = 640, 400
    view = look_at_view((4.6, 3.7, 1.6), (1.5, 0.0, 1.1))
    proj = perspective(70.0, w, h, *shift)
    frame = view_frame(view, proj, w, h, scale)
    assert frame is not None
    x0, y0, x1, y1 = frame.rect
    # square film pixels, `scale` film pixels per region pixel
    assert (x1 - x0) / frame.width == pytest.approx(1 / scale, rel=1e-6)
    assert (y1 - y0) / frame.height == pytest.approx(1 / scale, rel=1e-6)
    # the film covers the region
    assert x0 <= 1e-6 and y0 <= 1e-6 and x1 >= w - 1e-6 and y1 >= h - 1e-6
    rng = np.random.default_rng(1)
    for _ in range(20):
        ndc = rng.uniform(-0.95, 0.95, 2)
        # a point on the ray through this NDC position, 3 m in front
        inv = np.linalg.inv(proj @ view)
        near, far = inv @ np.array([*ndc, -1, 1]), inv @ np.array([*ndc, 1, 1])
        near, far = near[:3] / near[3], far[:3] / far[3]
        point = near + (far - near) / np.linalg.norm(far - near) * 3.0
        rx, ry = region_pixel(view, proj, point, w, h)
        fx_, fy_ = film_pixel(frame, point)
        # film (x right, y down, row 0 at the top) -> region (origin bottom-left)
        gx = x0 + fx_ / frame.width * (x1 - x0)
        gy = y1 - fy_ / frame.height * (y1 - y0)
        assert gx == pytest.approx(rx, abs=1e-4)
        assert gy == pytest.approx(ry, abs=1e-4)


def test_view_frame_centred_is_the_region():
    from fenestra.viewport import view_frame
    frame = view_frame(look_at_view((0, -5, 1), (0, 0, 1)), perspective(60.0, 300, 200), 300,
                       200, 0.5)
    assert (frame.width, frame.height) == (150, 100)
    assert frame.fov == pytest.approx(60.0)
    assert frame.rect == pytest.approx((0, 0, 300, 200))
    assert frame.position == pytest.approx((0, -5, 1))
    assert frame.look_at == pytest.approx((0, -4, 1))
    assert frame.up == pytest.approx((0, 0, 1))


def test_view_frame_orthographic_is_none():
    from fenestra.viewport import view_frame
    ortho = np.diag([0.2, 0.3, -0.01, 1.0])
    assert view_frame(np.eye(4), ortho, 300, 200) is None


def test_view_frame_of_the_camera_matches_the_final_render_camera(empty_file):
    """The camera view of the scene camera (Blender's own projection for it) gives the camera
    the final render uses."""
    import bpy
    from fenestra.export.camera import convert_camera
    from fenestra.viewport import view_frame
    scene = scenes.build_blender(empty_file)
    cam = scene.camera
    cam.rotation_euler = (1.2, 0.0, 0.7)
    bpy.context.view_layer.update()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    w, h = scene.render.resolution_x, scene.render.resolution_y
    proj = cam.calc_matrix_camera(depsgraph, x=w, y=h)
    view = cam.matrix_world.inverted()
    frame = view_frame([list(r) for r in view], [list(r) for r in proj], w, h, 1.0)
    final = convert_camera(cam, cam.matrix_world, scene.render, lambda m: None)
    assert (frame.width, frame.height) == (final.width, final.height)
    assert frame.fov == pytest.approx(final.fov, abs=1e-6)
    assert frame.position == pytest.approx(final.position, abs=1e-6)
    direction = np.subtract(frame.look_at, frame.position)
    final_direction = np.subtract(final.look_at, final.position)
    assert direction == pytest.approx(final_direction / np.linalg.norm(final_direction), abs=1e-6)
    assert np.dot(frame.up, final.up) == pytest.approx(1.0, abs=1e-6)


def test_texture_pixels_stay_within_half_float():
    """The viewport's RGBA16F texture: exposed sun-disc pixels (and any inf or NaN) must not
    become inf on upload."""
    from fenestra.engine_viewport import HALF_MAX, texture_rgba
    rgb = np.full((2, 3, 3), 0.5, dtype=np.float32)
    rgb[0, 0] = 2e5  # a sun-disc pixel after exposure
    rgb[0, 1], rgb[0, 2] = np.inf, np.nan
    pixels = texture_rgba(rgb)
    assert pixels.shape == (2, 3, 4) and pixels.dtype == np.float32
    assert np.isfinite(pixels.astype(np.float16)).all()
    top = pixels[1]  # bottom row first
    assert (top[0, :3] == HALF_MAX).all() and (top[1, :3] == HALF_MAX).all()
    assert (top[2, :3] == 0).all()
    assert (pixels[0, :, :3] == 0.5).all() and (pixels[..., 3] == 1).all()


# -- the background render --------------------------------------------------------------------

def _frame(x=2.0, scale=0.25):
    from fenestra.viewport import view_frame
    return view_frame(look_at_view((x, 3.5, 1.5), (2.0, 0.0, 1.2)), perspective(70.0, 160, 120),
                      160, 120, scale)


def _wait(predicate, timeout=20.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


OPTIONS = dict(emission="uniform", threads=2, rays_per_pass=1 << 12, seed=0)


def test_render_runs_restarts_and_stops():
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS)
    before = {t.name for t in threading.enumerate()}
    render.rebuild(scene, _frame())  # does not wait: test_rebuild_does_not_wait_for_the_build
    assert _wait(lambda: render.snapshot() is not None and render.snapshot().stats["passes"] >= 3)
    snapshot = render.snapshot()
    assert snapshot.rgb.shape == (30, 40, 3) and snapshot.frame == _frame()
    assert snapshot.luminance.max() > 0

    # a new view: restarted with the new camera (without waiting for the pass under way:
    # test_set_view_does_not_wait_for_the_pass)
    moved = _frame(x=2.5)
    start = time.monotonic()
    render.set_view(moved)
    assert _wait(lambda: render.snapshot().frame == moved)
    # Restarted, not continued: the session's clock began at the view change.
    assert render.snapshot().stats["seconds"] <= time.monotonic() - start + 0.05
    assert _wait(lambda: render.snapshot().stats["passes"] >= 2)

    # another film size
    bigger = _frame(x=2.5, scale=0.5)
    render.set_view(bigger)
    assert _wait(lambda: render.snapshot().frame == bigger)
    assert render.snapshot().rgb.shape == (60, 80, 3)

    start = time.monotonic()
    assert render.stop()
    assert time.monotonic() - start < 0.5
    assert render.state == "stopped"
    assert {t.name for t in threading.enumerate()} == before


# "Does not wait" as an ordering, not a time bound (a loaded 2-core machine can stall any
# thread for tens of milliseconds): the step waited for is held open until the test ends it,
# or for HOLD seconds, so a call that waited would return only after HOLD.
HOLD = 10.0


def test_rebuild_does_not_wait_for_the_build(monkeypatch):
    """The Session (BVH) is built in the worker: rebuild() returns while the constructor is
    still running."""
    from fenestra import _core
    from fenestra.viewport import ViewportRender
    entered, release = threading.Event(), threading.Event()
    build = _core.Session

    def held_build(*args, **kwargs):
        entered.set()
        release.wait(HOLD)
        return build(*args, **kwargs)

    monkeypatch.setattr(_core, "Session", held_build)
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS)
    try:
        render.rebuild(scene, _frame())
        assert not release.is_set() and render.state == "building"
        assert render.snapshot() is None
        assert entered.wait(HOLD)  # the worker is in the constructor
        release.set()
        assert _wait(lambda: render.snapshot() is not None
                     and render.snapshot().stats["passes"] > 0)
    finally:
        release.set()
        render.stop()


def _viewport_workers() -> int:
    return sum(t.name.startswith("fenestra-viewport") for t in threading.enumerate())


def test_rebuilds_are_coalesced(monkeypatch):
    """A BVH build cannot be cancelled: while one is in flight, new scenes replace each other
    as the one pending build, and the worker builds only the newest after it."""
    import fenestra as fx
    from fenestra import _core
    from fenestra.viewport import ViewportRender
    release = threading.Event()
    built = []
    build = _core.Session

    def held_build(scene, *args, **kwargs):
        built.append(scene)
        if len(built) == 1:
            release.wait(HOLD)
        return build(scene, *args, **kwargs)

    monkeypatch.setattr(_core, "Session", held_build)
    scene, _camera, _sensors = scenes.build_fx()
    dark = fx.Scene()
    dark.add_mesh(*scenes.rectangle((0, 0, 0), (4, 0, 0), (0, 4, 0)), material=fx.Diffuse(0.5))
    render = ViewportRender(OPTIONS)
    try:
        render.rebuild(scene, _frame())
        assert _wait(lambda: len(built) == 1) and render.building
        for _ in range(5):  # a burst of edits while the first scene is being built
            render.rebuild(scene, _frame())
        render.rebuild(dark, _frame(x=2.4))
        assert _viewport_workers() == 1 and render.state == "building"
        release.set()
        assert _wait(lambda: render.state == "rendering" and render.snapshot() is not None)
        assert built == [scene, dark] and not render.building
        assert render.snapshot().frame == _frame(x=2.4)
        assert _wait(lambda: render.snapshot().stats["passes"] > 0)
        assert render.snapshot().luminance.max() == 0  # the dark scene
    finally:
        release.set()
        assert render.stop()
    assert _viewport_workers() == 0


class _EndlessPasses:
    """A session whose passes last until cancelled (or HOLD seconds)."""

    def __init__(self, session):
        self._session = session
        self.running, self.cancelled = threading.Event(), threading.Event()

    def run(self, passes=None, seconds=None):
        self.running.set()
        self.cancelled.wait(HOLD)
        self.cancelled.clear()

    def cancel(self):
        self.cancelled.set()

    def __getattr__(self, name):
        return getattr(self._session, name)


def test_set_view_does_not_wait_for_the_pass(monkeypatch):
    """A new view cancels the pass under way rather than waiting for it, and the worker then
    restarts the session with the new camera."""
    from fenestra import _core
    from fenestra.viewport import ViewportRender
    sessions = []
    build = _core.Session

    def endless(*args, **kwargs):
        sessions.append(_EndlessPasses(build(*args, **kwargs)))
        return sessions[-1]

    monkeypatch.setattr(_core, "Session", endless)
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS)
    try:
        render.rebuild(scene, _frame())
        assert _wait(lambda: sessions and sessions[0].running.is_set())
        moved = _frame(x=2.5)
        start = time.monotonic()
        render.set_view(moved)
        assert time.monotonic() - start < HOLD / 2  # returned, not after the pass
        assert _wait(lambda: render.snapshot().frame == moved)
    finally:
        render.stop()


def test_render_matches_a_direct_session():
    """The viewport's session is an ordinary one: same seed, same passes, same image."""
    import fenestra as fx
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    frame = _frame()
    render = ViewportRender(dict(OPTIONS, threads=1), pass_limit=4)
    render.rebuild(scene, frame)
    assert _wait(lambda: render.state == "done")
    got = render.snapshot()
    render.stop()
    session = fx.Session(scene, camera=frame.camera(), **dict(OPTIONS, threads=1))
    session.run(passes=4)
    assert got.stats["passes"] == 4
    np.testing.assert_array_equal(got.luminance, session.luminance())


def test_rebuild_replaces_the_scene_and_budgets():
    import fenestra as fx
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS, pass_limit=3)
    render.rebuild(scene, _frame())
    assert _wait(lambda: render.state == "done")
    assert render.snapshot().stats["passes"] == 3
    # a done render goes on for a new view, and when the budget grows
    render.set_view(_frame(x=2.2))
    assert _wait(lambda: render.state == "done" and render.snapshot().frame == _frame(x=2.2))
    render.set_limits(pass_limit=6)
    assert _wait(lambda: render.state == "done" and render.snapshot().stats["passes"] == 6)

    dark = fx.Scene()
    dark.add_mesh(*scenes.rectangle((0, 0, 0), (4, 0, 0), (0, 4, 0)), material=fx.Diffuse(0.5))
    render.rebuild(dark, _frame())
    assert _wait(lambda: render.state == "done")
    assert render.snapshot().luminance.max() == 0  # no sky, no sun
    render.stop()


def test_errors_are_reported_not_raised():
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(dict(OPTIONS, emission="no-such-strategy"))
    render.rebuild(scene, _frame())
    assert _wait(lambda: render.state == "error")
    assert "no-such-strategy" in render.error or render.error
    assert render.snapshot() is None
    render.stop()


def test_fail_then_rebuild():
    """A scene that cannot be exported shows as an error; the next good scene renders."""
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS)
    render.rebuild(scene, _frame())
    assert _wait(lambda: render.state == "rendering")
    render.fail("the scene has a problem")
    assert render.state == "error" and render.error == "the scene has a problem"
    assert render.snapshot() is None
    render.rebuild(scene, _frame())
    assert _wait(lambda: render.snapshot() is not None and render.snapshot().stats["passes"] > 0)
    assert render.stop()


def test_stop_while_building_returns():
    """A worker still building (or never started) does not hold up the teardown."""
    from fenestra.viewport import ViewportRender
    scene, _camera, _sensors = scenes.build_fx()
    render = ViewportRender(OPTIONS)
    render.rebuild(scene, _frame())
    start = time.monotonic()
    render.stop()
    assert time.monotonic() - start < 2.5
    render.rebuild(scene, _frame())  # ignored once stopped
    assert render.state == "stopped"


# -- which updates restart the viewport -------------------------------------------------------

def _view_engine():
    """The viewport half of the engine (ViewportMixin), without the GPU."""
    from fenestra.engine_viewport import ViewportMixin
    return type("Engine", (ViewportMixin,), {"update_stats": lambda self, *_text: None})()


@pytest.fixture
def restarts(empty_file, monkeypatch):
    """The room with the viewport engine's view_update on every depsgraph update, as Blender
    calls it in Rendered shading; check(change) applies the change, evaluates the depsgraph
    and tells whether the engine exported the scene again (what restarts the render)."""
    import bpy
    from fenestra import engine_viewport
    scenes.build_blender(empty_file)
    exports = []
    export = engine_viewport.export_depsgraph
    monkeypatch.setattr(engine_viewport, "export_depsgraph",
                        lambda *a, **k: exports.append(1) or export(*a, **k))
    view = _view_engine()
    view.view_update(bpy.context, bpy.context.evaluated_depsgraph_get())  # the first export
    assert exports == [1]
    handler = lambda _scene, graph: view.view_update(bpy.context, graph)  # noqa: E731

    def check(change) -> bool:
        exports.clear()
        change()
        bpy.context.view_layer.update()
        return bool(exports)

    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        yield check
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
        view._stop_viewport()


def test_scene_changed_filters_updates(restarts):
    import bpy
    scene = bpy.context.scene
    table = bpy.data.objects["table"]
    assert not restarts(lambda: bpy.data.objects["floor"].select_set(True))
    assert not restarts(lambda: setattr(scene.fenestra, "exposure", 0.5))
    assert not restarts(lambda: setattr(scene.fenestra, "viewport_pixel_size", "4"))
    assert not restarts(lambda: setattr(scene.camera, "location", (1.0, 1.0, 2.0)))
    assert not restarts(lambda: setattr(bpy.data.objects["sensors"], "location", (0, 0, 0.1)))
    assert restarts(lambda: setattr(table, "location", (0.25, 0.0, 0.0)))
    assert restarts(lambda: setattr(scene.fenestra, "emission", "adaptive"))
    assert restarts(lambda: setattr(scene.fenestra, "use_defensive", True))
    assert restarts(lambda: setattr(scene.fenestra, "defensive", 0.5))
    assert restarts(lambda: setattr(scene.fenestra, "guiding", True))
    assert restarts(lambda: setattr(scene.fenestra, "learned_roulette", False))
    assert restarts(lambda: setattr(scene.fenestra, "aim_at_glass", False))
    assert restarts(lambda: setattr(scene.world.fenestra, "cie_type", 3))
    material = bpy.data.materials["table"]
    assert restarts(lambda: setattr(material.fenestra, "type", "BLACK"))
    assert restarts(lambda: setattr(table.fenestra, "is_sensor_grid", True))
    assert restarts(lambda: table.hide_set(True))


def test_restarts_for_geometry_material_nodes_and_the_sun_lamp(restarts):
    """A mesh edit (vertex data, bmesh), a Principled input, and the Sun lamp the world uses
    (its rotation, its Fenestra illuminance) each restart the viewport render."""
    import bmesh
    import bpy
    scene = bpy.context.scene
    mesh = bpy.data.objects["table"].data

    def move_vertex():
        mesh.vertices[0].co.z += 0.125
        mesh.update()

    def bmesh_edit():
        bm = bmesh.new()
        bm.from_mesh(mesh)
        bm.verts.ensure_lookup_table()
        bm.verts[1].co.x -= 0.125
        bm.to_mesh(mesh)
        bm.free()
        mesh.update()

    assert restarts(move_vertex)
    assert restarts(bmesh_edit)
    bsdf = bpy.data.materials["table"].node_tree.nodes["Principled BSDF"]
    assert restarts(lambda: setattr(bsdf.inputs["Base Color"], "default_value",
                                    (0.25, 0.5, 0.75, 1.0)))
    assert restarts(lambda: setattr(bsdf.inputs["Transmission"], "default_value", 1.0))

    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    scene.collection.objects.link(sun)
    world = scene.world.fenestra
    assert restarts(lambda: setattr(world, "sun_position", "LAMP"))
    assert restarts(lambda: setattr(world, "sun_object", sun))
    assert restarts(lambda: setattr(sun, "rotation_euler", (0.5, 0.0, 0.25)))
    assert restarts(lambda: setattr(sun.data.fenestra, "normal_illuminance", 50000.0))
    assert restarts(lambda: setattr(sun.data, "angle", 0.02))
    assert not restarts(lambda: sun.select_set(True))
    assert not restarts(lambda: bpy.ops.object.select_all(action="DESELECT"))


def test_restarts_for_objects_modifiers_collections_and_the_world(restarts):
    """Adding or deleting an object, a modifier and its settings, excluding a collection and
    another world each restart the viewport render."""
    import bpy
    scene = bpy.context.scene
    table = bpy.data.objects["table"]
    box = bpy.data.objects.new("box", table.data)
    assert restarts(lambda: scene.collection.objects.link(box))
    assert restarts(lambda: bpy.data.objects.remove(box))
    assert restarts(lambda: table.modifiers.new("array", "ARRAY"))
    modifier = table.modifiers["array"]
    assert restarts(lambda: setattr(modifier, "count", 3))
    assert restarts(lambda: setattr(modifier, "show_viewport", False))

    def new_collection():
        furniture = bpy.data.collections.new("furniture")
        scene.collection.children.link(furniture)
        furniture.objects.link(bpy.data.objects.new("chair", table.data))

    assert restarts(new_collection)
    layer = bpy.context.view_layer.layer_collection.children["furniture"]
    assert restarts(lambda: setattr(layer, "exclude", True))
    assert restarts(lambda: setattr(scene, "world", bpy.data.worlds.new("Overcast")))


def test_edit_mode_selection_does_not_restart(restarts):
    """Selecting in Edit Mode tags the mesh for a shading update (the selection is drawn), not
    its geometry: no restart; moving the selection, hiding or tagging faces does restart."""
    import bpy
    table = bpy.data.objects["table"]
    bpy.context.view_layer.objects.active = table
    table.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="FACE")  # tags the geometry (the selection is flushed)
    bpy.context.view_layer.update()
    try:
        assert not restarts(lambda: bpy.ops.mesh.select_all(action="SELECT"))
        assert not restarts(lambda: bpy.ops.mesh.select_all(action="DESELECT"))
        assert not restarts(lambda: bpy.ops.mesh.select_random(seed=1))
        assert restarts(lambda: bpy.ops.transform.translate(value=(0.0, 0.0, 0.125)))
        assert restarts(lambda: bpy.ops.fenestra.tag_faces(kind="WINDOW"))
        assert restarts(lambda: bpy.ops.mesh.hide())
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")


def test_view_draw_builds_the_session_with_the_render_settings(empty_file, monkeypatch):
    """view_draw, as Blender calls it for a 3D view, builds the viewport's Session with the
    Emission panel's settings: Defensive unchecked gives the strategy's default (None), and
    checking it rebuilds the Session with the fraction."""
    import types

    import bpy
    from fenestra import _core, engine_viewport
    sessions = []
    build = _core.Session
    monkeypatch.setattr(_core, "Session", lambda *a, **k: sessions.append(k) or build(*a, **k))
    monkeypatch.setattr(engine_viewport, "_Texture", lambda *_a: None)  # no GPU headless
    scene = scenes.build_blender(empty_file)
    scene.fenestra.emission = "portal"
    scene.fenestra.defensive = 0.25
    context = types.SimpleNamespace(
        region=types.SimpleNamespace(width=160, height=120),
        region_data=types.SimpleNamespace(view_matrix=look_at_view((2, 3.5, 1.5), (2, 0, 1.2)),
                                          window_matrix=perspective(70.0, 160, 120)))
    view = _view_engine()

    def update_and_draw(builds):
        depsgraph = bpy.context.evaluated_depsgraph_get()
        view.view_update(bpy.context, depsgraph)
        view.view_draw(context, depsgraph)
        assert _wait(lambda: len(sessions) == builds
                     and view._vp().state in ("rendering", "done"))

    try:
        update_and_draw(1)
        assert sessions[0]["emission"] == "portal" and sessions[0]["defensive"] is None
        scene.fenestra.use_defensive = True
        update_and_draw(2)
        assert sessions[1]["emission"] == "portal" and sessions[1]["defensive"] == 0.25
    finally:
        view._stop_viewport()


def test_edits_during_a_build_export_once_after_it(empty_file, monkeypatch):
    """view_update exports a changed scene only when no build is in flight; edits meanwhile
    mark it out of date, and the draw after the build exports it once."""
    import bpy
    from fenestra import _core, engine_viewport
    scenes.build_blender(empty_file)
    exports = []
    export = engine_viewport.export_depsgraph
    monkeypatch.setattr(engine_viewport, "export_depsgraph",
                        lambda *a, **k: exports.append(1) or export(*a, **k))
    release = threading.Event()
    build = _core.Session
    monkeypatch.setattr(_core, "Session",
                        lambda *a, **k: release.wait(HOLD) and build(*a, **k))
    view = _view_engine()
    handler = lambda _scene, graph: view.view_update(bpy.context, graph)  # noqa: E731
    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        view.view_update(bpy.context, bpy.context.evaluated_depsgraph_get())
        assert len(exports) == 1
        render = view._vp()
        render.rebuild(view._fenestra_pending_scene, _frame())  # what view_draw does
        view._fenestra_pending_scene = None
        table = bpy.data.objects["table"]
        for x in (0.1, 0.2, 0.3):  # dragging the table while the BVH is built
            table.location.x = x
            bpy.context.view_layer.update()
        assert len(exports) == 1 and view._fenestra_scene_dirty
        release.set()
        assert _wait(lambda: not render.building)
        view._export_when_due(render, bpy.context.evaluated_depsgraph_get())  # view_draw
        assert len(exports) == 2 and view._fenestra_pending_scene is not None
        assert not view._fenestra_scene_dirty
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
        release.set()
        view._stop_viewport()


# -- the false-colour overlay's data ----------------------------------------------------------

def test_lux_overlay_data(empty_file):
    import bpy
    from fenestra import overlay
    from fenestra.engine import store_lux
    from fenestra.false_colour import VIRIDIS
    scenes.build_blender(empty_file)
    grid = bpy.data.objects["sensors"]
    assert overlay.sensor_lux_triangles(grid) is None  # no result yet
    lux = np.array([10.0, 100, 1000, 20, 200, 2000, 30, 300, 3000], dtype=np.float32)
    assert store_lux("sensors", lux) is None
    points, values = overlay.sensor_lux_triangles(grid)
    assert points.shape == (9 * 2 * 3, 3) and values.shape == (54,)
    assert sorted(set(values.tolist())) == sorted(lux.tolist())
    assert np.allclose(points[:, 2], 0.75)
    lo, hi = overlay.lux_scale(values)
    assert (lo, hi) == (10.0, 3000.0)
    t = overlay.lux_position([10.0, 3000.0, 0.0, 1e6], lo, hi)
    assert t.tolist() == [0.0, 1.0, 0.0, 1.0]
    colours = overlay.colour_map(np.array([0.0, 1.0]))
    assert np.allclose(colours[0], VIRIDIS[0]) and np.allclose(colours[1], VIRIDIS[-1])
    # The bar's ends say 10 lx and 3,000 lx; the title does not repeat them.
    assert overlay.legend_text(values) == "Illuminance (log scale)"
    assert overlay.legend_text(np.full(4, 500.0)) == "Illuminance 500 lx everywhere (log scale)"
    assert overlay.lux_scale(np.zeros(3)) == (1.0, 10.0)
    grid.fenestra.is_sensor_grid = False
    assert overlay.sensor_lux_triangles(grid) is None
    bpy.context.window_manager.fenestra_show_lux = False  # the toggle (no handler headless)
    bpy.context.window_manager.fenestra_show_lux = True

"""The scene generators in scenes/: they run, their files load with the expected portal tags,
camera, region and sensors, they render, and the inner room is light-tight except for the gap
under its door."""
import importlib.util
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fenestra as fx
from fenestra.geometry import box, rectangle
from mesh_groups import connected_components

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
GENERATORS = {"inner_room": SCENES / "inner_room" / "make_inner_room.py",
              "two_windows": SCENES / "two_windows" / "make_two_windows.py"}
FILES = {"inner_room": "inner_room", "inner_room_gap": "inner_room",
         "two_windows": "two_windows"}  # scene file stem -> generator


def _module(name):
    spec = importlib.util.spec_from_file_location(f"scene_{name}", GENERATORS[name])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Run each generator as a script into a temporary directory; stem -> path."""
    out = tmp_path_factory.mktemp("scenes")
    for script in GENERATORS.values():
        subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True,
                       timeout=60)
    return {stem: out / f"{stem}.fenestra.json" for stem in FILES}


@pytest.fixture(scope="module")
def inner():
    return _module("inner_room")


def _tagged(scene, tag):
    sel = scene.portal_tags == tag
    tris = scene.triangles[sel]
    return tris, scene.vertices[np.unique(tris)]


@pytest.mark.parametrize("stem", sorted(FILES))
def test_scene_file_loads_with_camera_region_sensors(generated, stem):
    scene = fx.load_scene(str(generated[stem]))
    assert 0 < scene.triangle_count < 5000  # commit-size small
    assert scene.sky is not None and scene.sun is not None
    cam = scene.camera
    assert cam is not None
    assert (cam.width, cam.height) == ((64, 48) if stem == "two_windows" else (160, 120))
    x0, y0, x1, y1 = scene.region
    assert 0 <= x0 < x1 <= cam.width and 0 <= y0 < y1 <= cam.height
    assert scene.sensors is not None and len(scene.sensors) >= 4
    np.testing.assert_allclose(np.linalg.norm(scene.sensors.normals, axis=1), 1.0)
    # The committed copy next to the generator is the same scene.
    committed = fx.load_scene(str(GENERATORS[FILES[stem]].parent / generated[stem].name))
    assert committed.triangle_count == scene.triangle_count
    np.testing.assert_array_equal(committed.portal_tags, scene.portal_tags)
    np.testing.assert_array_equal(committed.vertices, scene.vertices)
    assert committed.region == scene.region


def test_daylit_room_file_is_its_generator():
    """The committed default scene is what make_daylit_room.build() makes (the two once
    disagreed on the ground's size)."""
    spec = importlib.util.spec_from_file_location(
        "scene_daylit_room", SCENES / "daylit_room" / "make_daylit_room.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    built = module.build()
    committed = fx.load_scene(str(SCENES / "daylit_room" / "daylit_room.fenestra.json"))
    assert committed.meshes == built.meshes
    for name in ("vertices", "triangles", "portal_tags", "material_ids"):
        np.testing.assert_array_equal(getattr(committed, name), getattr(built, name), name)
    np.testing.assert_array_equal(committed.sky.values, built.sky.values)
    assert committed.region == built.region


def test_inner_room_tags_window_and_doorway(generated, inner):
    scene = fx.load_scene(str(generated["inner_room"]))
    assert set(np.unique(scene.portal_tags)) == {0, 1, 3}
    kinds = [scene.materials[i].kind for i in scene.material_ids[scene.portal_tags == 1]]
    assert kinds and set(kinds) == {"glass"}
    tris, pts = _tagged(scene, 1)
    wx0, wz0, wx1, wz1 = inner.WINDOW
    np.testing.assert_allclose(pts.min(axis=0), [wx0, inner.WINDOW_PANE_Y, wz0], atol=1e-5)
    np.testing.assert_allclose(pts.max(axis=0), [wx1, inner.WINDOW_PANE_Y, wz1], atol=1e-5)
    # The open doorway's frame: one connected group whose hull is the doorway's box.
    tris, pts = _tagged(scene, 3)
    assert len(connected_components(tris)) == 1
    dx0, dz0, dx1, dz1 = inner.DOORWAY  # in the north wall y 5..5.2
    y = inner.OUTER[3]
    np.testing.assert_allclose(pts.min(axis=0), [dx0, y, dz0], atol=1e-5)
    np.testing.assert_allclose(pts.max(axis=0), [dx1, y + inner.T, dz1], atol=1e-5)


def test_inner_room_gap_tags_only_the_gap(generated, inner):
    scene = fx.load_scene(str(generated["inner_room_gap"]))
    assert set(np.unique(scene.portal_tags)) == {0, 3}
    tris, pts = _tagged(scene, 3)
    assert len(connected_components(tris)) == 1
    # Exactly the slot's eight corners, so the convex hull is the slot.
    y0, z0, y1, _ = inner.DOOR
    lx0, lx1 = inner.LEAF_X
    corners = {(x, y, z) for x in (lx0, lx1) for y in (y0, y1) for z in (z0, z0 + inner.GAP)}
    assert {tuple(np.round(p.astype(np.float64), 4)) for p in pts} == \
        {tuple(np.round(c, 4)) for c in corners}
    # Same geometry as the main file, only the tags differ.
    main = fx.load_scene(str(generated["inner_room"]))
    np.testing.assert_array_equal(main.vertices, scene.vertices)
    np.testing.assert_array_equal(main.triangles, scene.triangles)


def test_two_windows_tags_both_panes(generated):
    scene = fx.load_scene(str(generated["two_windows"]))
    assert set(np.unique(scene.portal_tags)) == {0, 1}
    kinds = [scene.materials[i].kind for i in scene.material_ids[scene.portal_tags == 1]]
    assert set(kinds) == {"glass"}
    tris, pts = _tagged(scene, 1)
    assert len(connected_components(tris)) == 2  # two separate panes, one behind the other
    assert len(np.unique(np.round(pts[:, 1], 4))) == 2


@pytest.mark.parametrize("stem", sorted(FILES))
def test_short_uniform_render(generated, stem):
    scene = fx.load_scene(str(generated[stem]))
    session = fx.Session(scene, rays_per_pass=2 ** 14)
    session.run(passes=2)
    lum = session.luminance()
    assert lum.shape == (scene.camera.height, scene.camera.width)
    assert np.all(np.isfinite(lum)) and np.all(lum >= 0)
    e = session.illuminance()
    assert np.all(np.isfinite(e)) and np.all(e >= 0)


def _inner_sensors(inner, closed):
    """Inner-room sensor illuminance with the sun and sky kept, plus a bright lamp in the outer
    room facing the door so that enough light passes the 2 cm gap in a short run. `closed`
    seals the gap with a black strip 2 cm thick in the middle of the leaf's thickness, reaching
    1 cm into the threshold, the leaf and the jambs. A solid strip, not a single rectangle:
    a ray can slip between two triangles that share an edge (Embree is not watertight unless
    built robust), about once per million hits, and would then be caught by the far face."""
    scene = inner.build()
    y0, _, y1, _ = inner.DOOR
    scene.add_mesh(*rectangle((inner.OUTER[2] - 0.1, y0, 0.0), (0, y1 - y0, 0), (0, 0, 0.3)),
                   material=fx.Emitter(2e7), name="lamp")
    if closed:
        xm = 0.5 * sum(inner.LEAF_X)
        seal = box((xm - 0.01, y0 - 0.01, -0.01), (xm + 0.01, y1 + 0.01, inner.GAP + 0.01))
        scene.add_mesh(*seal, material=fx.Black(), name="seal")
    scene.camera = None  # sensors only
    session = fx.Session(scene, rays_per_pass=2 ** 16, seed=3)
    session.run(passes=96 if closed else 24)
    e = session.illuminance()
    return e[inner.inner_sensor_indices()], np.delete(e, inner.inner_sensor_indices())


def test_inner_room_lit_only_through_the_gap(inner):
    inside, outside = _inner_sensors(inner, closed=False)
    assert np.all(inside > 0), inside
    assert np.all(outside > 0)
    inside, outside = _inner_sensors(inner, closed=True)
    assert np.all(outside > 0)
    np.testing.assert_array_equal(inside, 0.0)  # no other path: not one ray, not one sky sample

"""The house scene (scenes/house/make_house.py): the generator runs, its three files load with
the expected tags, materials, camera, region and sensors, the house is light-tight once its
windows are covered, and a short render gives sane numbers."""
import importlib.util
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fenestra as fx
from mesh_groups import connected_components

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
GENERATOR = ROOT / "scenes" / "house" / "make_house.py"
STEMS = ("house", "house_tagged", "house_snow")


@pytest.fixture(scope="module")
def house():
    spec = importlib.util.spec_from_file_location("scene_house", GENERATOR)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Run the generator as a script into a temporary directory; stem -> loaded scene."""
    out = tmp_path_factory.mktemp("house")
    subprocess.run([sys.executable, str(GENERATOR), str(out)], check=True, capture_output=True,
                   timeout=60)
    return {stem: fx.load_scene(str(out / f"{stem}.fenestra.json")) for stem in STEMS}


def _mesh_materials(scene, name):
    for mesh, first, count in scene.meshes:
        if mesh == name:
            return [scene.materials[i] for i in np.unique(scene.material_ids[first:first + count])]
    raise KeyError(name)


@pytest.mark.parametrize("stem", STEMS)
def test_files_load_with_camera_region_sensors(generated, house, stem):
    scene = generated[stem]
    assert 0 < scene.triangle_count < 5000
    assert scene.sky is not None and scene.sun is not None
    cam = scene.camera
    assert (cam.width, cam.height) == (160, 120)
    # The camera stands in the upper south-west bedroom.
    x, y, z = cam.position
    assert 0.25 < x < 4.94 and 0.25 < y < 4.44 and house.FLOORS[1] < z < house.CEILINGS[1]
    assert tuple(scene.region) == house.REGION
    x0, y0, x1, y1 = scene.region
    assert 0 <= x0 < x1 <= cam.width and 0 <= y0 < y1 <= cam.height
    sensors = scene.sensors
    assert len(sensors) == len(house.SENSORS) >= 12
    np.testing.assert_allclose(sensors.normals, np.tile([0, 0, 1], (len(sensors), 1)))
    grid = sensors.points[:len(house.CAMERA_ROOM_SENSORS)]
    assert len(grid) >= 6
    assert np.all((grid[:, 0] > 0.25) & (grid[:, 0] < 4.94) & (grid[:, 1] > 0.25)
                  & (grid[:, 1] < 4.44))
    np.testing.assert_allclose(grid[:, 2], house.FLOORS[1] + 0.8)
    assert {round(z, 6) for z in sensors.points[:, 2]} == {0.8, house.FLOORS[1] + 0.8}
    # Same geometry in every variant.
    main = generated["house"]
    np.testing.assert_array_equal(scene.vertices, main.vertices)
    np.testing.assert_array_equal(scene.triangles, main.triangles)
    # The committed copy next to the generator is the same scene.
    committed_path = GENERATOR.parent / f"{stem}.fenestra.json"
    committed = fx.load_scene(str(committed_path))
    np.testing.assert_array_equal(committed.vertices, scene.vertices)
    np.testing.assert_array_equal(committed.portal_tags, scene.portal_tags)
    assert committed.region == scene.region
    for path in (committed_path, committed_path.with_suffix(".bin")):
        assert path.stat().st_size < 400_000


def test_region_sees_an_indirectly_lit_wall(house):
    seen, _, sunlit = house.region_surfaces(house.build())
    assert set(seen) == {"interior_walls"}
    assert not sunlit.any()


@pytest.mark.parametrize("stem", ["house", "house_snow"])
def test_untagged_variants_have_no_tags(generated, stem):
    assert not generated[stem].portal_tags.any()


def test_tagged_variant_tags_every_pane(generated, house):
    scene = generated["house_tagged"]
    assert set(np.unique(scene.portal_tags)) == {0, 1}
    kinds = {scene.materials[i].kind for i in scene.material_ids[scene.portal_tags == 1]}
    assert kinds == {"glass"}
    # Every glass triangle is tagged, and nothing else.
    glass = np.array([scene.materials[i].kind == "glass" for i in scene.material_ids])
    np.testing.assert_array_equal(glass, scene.portal_tags == 1)
    groups = connected_components(scene.triangles[scene.portal_tags == 1])
    assert len(groups) == len(house.windows()) >= 12
    # Windows on all four facades, on both storeys.
    places = set()
    for group in groups:
        p = scene.vertices[sorted(group)].astype(np.float64)
        span = p.max(axis=0) - p.min(axis=0)
        axis = int(np.argmin(span[:2]))          # the pane's normal axis (0 = x, 1 = y)
        assert span[axis] < 1e-6 and 1.0 - 1e-6 <= span[1 - axis] <= 1.6 + 1e-6
        assert 1.2 - 1e-6 <= span[2] <= 1.5 + 1e-6
        side = "WE"[int(p[0, 0] > 5)] if axis == 0 else "SN"[int(p[0, 1] > 4)]
        places.add((side, int(p[:, 2].min() > house.FLOORS[1])))
        assert np.round(p[:, 2].min() - house.FLOORS[int(p[:, 2].min() > 3)], 4) == house.SILL
    assert places == {(s, k) for s in "SNWE" for k in (0, 1)}


def test_snow_variant_ground(generated, house):
    for stem, rho in (("house", house.GROUND_RHO), ("house_snow", house.SNOW_RHO)):
        (ground,) = _mesh_materials(generated[stem], "ground")
        assert ground.kind == "diffuse"
        np.testing.assert_allclose(ground.reflectance, rho)
    assert house.SNOW_RHO == 0.85 and house.GROUND_RHO == 0.2
    # Everything else is the same.
    a, b = generated["house"], generated["house_snow"]
    assert [m[0] for m in a.meshes] == [m[0] for m in b.meshes]
    for name, _, _ in a.meshes:
        if name != "ground":
            assert [_describe(m) for m in _mesh_materials(a, name)] == \
                [_describe(m) for m in _mesh_materials(b, name)]


def _describe(material):
    return (material.kind, tuple(material.reflectance), material.ior, material.transmissivity)


def _render(house, closed):
    scene = house.build(closed=closed)
    session = fx.Session(scene, rays_per_pass=2 ** 16, seed=7)
    session.run(passes=16)
    return session.luminance(), session.illuminance()


def test_light_tight_when_the_windows_are_covered(house):
    """Every sensor is inside, and so is the camera; with each pane covered by a black box,
    not one forward ray and not one direct sky or sun sample reaches any of them, the sun and
    sky still on. (A heavier run of the same check, 10^8 rays, is in the generator's notes.)"""
    lum, lux = _render(house, closed=False)
    assert np.all(lux > 0) and lum.mean() > 0
    lum, lux = _render(house, closed=True)
    np.testing.assert_array_equal(lux, 0.0)
    np.testing.assert_array_equal(lum, 0.0)


@pytest.mark.parametrize("stem", STEMS)
def test_short_uniform_render(generated, stem):
    scene = generated[stem]
    session = fx.Session(scene, emission="uniform", rays_per_pass=2 ** 14)
    session.run(passes=2)
    lum = session.luminance()
    assert lum.shape == (120, 160)
    assert np.all(np.isfinite(lum)) and np.all(lum >= 0) and lum.max() > 0
    e = session.illuminance()
    assert np.all(np.isfinite(e)) and np.all(e >= 0)

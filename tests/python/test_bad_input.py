"""Bad input is refused with a Python exception that says what is wrong, and the process
survives it: after every test, a tiny valid scene is built and rendered (the autouse fixture
`module_still_works`)."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry


# ---- helpers ----------------------------------------------------------------------------

def square():
    """A unit square in the z=0 plane: 4 vertices, 2 triangles."""
    return geometry.rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0))


def tiny_scene():
    """A floor under a uniform sky: the smallest scene that renders something."""
    scene = fx.Scene()
    scene.add_mesh(*square(), material=fx.Diffuse(0.5), name="floor")
    scene.sky = fx.Sky.uniform(1000)
    return scene


def tiny_camera(width=4, height=3):
    return fx.Camera((0.5, 0.5, 1.0), (0.5, 0.5, 0.0), up=(0, 1, 0), fov=60,
                     width=width, height=height)


def tiny_sensors():
    return fx.Sensors(np.array([[0.5, 0.5, 0.0]]), np.array([[0.0, 0.0, 1.0]]))


def render_tiny():
    """Builds and renders the tiny scene; its floor reads about pi * 1000 lux."""
    session = fx.Session(tiny_scene(), camera=tiny_camera(), sensors=tiny_sensors(), seed=1,
                         rays_per_pass=2048)
    assert session.run(passes=1)
    lum, e = session.luminance(), session.illuminance()
    assert lum.shape == (3, 4) and np.isfinite(lum).all() and lum.mean() > 0
    assert e.shape == (1,) and np.isfinite(e).all() and e[0] > 0


@pytest.fixture(autouse=True)
def module_still_works():
    """After each test, the module still builds and renders a valid scene."""
    yield
    render_tiny()


@pytest.fixture
def saved_scene(tmp_path):
    """A valid scene saved to disk: (json path, sidecar path)."""
    scene = tiny_scene()
    scene.camera = tiny_camera()
    scene.sensors = tiny_sensors()
    path = tmp_path / "room.fenestra.json"
    scene.save(str(path))
    sidecar = tmp_path / "room.fenestra.bin"
    assert sidecar.is_file()
    fx.load_scene(str(path))  # the unmodified pair loads
    return path, sidecar


# ---- meshes -----------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_vertices(bad):
    v, t = square()
    v[2, 1] = bad
    with pytest.raises(ValueError, match=r"mesh 'floor': vertices contain NaN or infinite"):
        fx.Scene().add_mesh(v, t, name="floor")


def test_vertices_beyond_float32_range():
    """Finite doubles that overflow the float32 the scene stores become infinite vertices
    (and a scene file that cannot be loaded back); they must be refused like infinities."""
    v, t = square()
    v[1, 0] = 1e39
    scene = fx.Scene()
    with pytest.raises(ValueError, match=r"(?i)mesh 'floor': vertices.*(infinite|range|float)"):
        scene.add_mesh(v, t, name="floor")


HUGE_COORDINATE_SCRIPT = """
import numpy as np, fenestra as fx
from fenestra import geometry
v, t = geometry.rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0))
v[1, 0] = 1e19  # finite in float32, beyond what the ray tracer accepts (about 1.8e18)
scene = fx.Scene()
try:
    scene.add_mesh(v, t, name="floor")
except ValueError as error:
    print("refused:", error)
    raise SystemExit(0)
scene.sky = fx.Sky.uniform(1000)
session = fx.Session(scene, sensors=fx.Sensors(np.array([[0.5, 0.5, 0.0]]),
                                               np.array([[0.0, 0.0, 1.0]])), rays_per_pass=1000)
session.run(passes=1)
print("rendered:", session.illuminance())
"""


def test_huge_coordinates_do_not_kill_the_process():
    """A vertex at 1e19 m is finite even in float32, but Embree aborts the whole process on
    rays that far out (assertion ray.valid()). Run in a child process: it must either refuse
    the mesh with a ValueError or render; it must not die of a signal."""
    env = dict(os.environ, PYTHONPATH=str(pathlib.Path(fx.__file__).resolve().parents[1]))
    child = subprocess.run([sys.executable, "-c", HUGE_COORDINATE_SCRIPT], env=env,
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, (
        f"child exited with {child.returncode} (negative: killed by signal "
        f"{-child.returncode})\n{child.stderr[-2000:]}")
    assert child.stdout.startswith(("refused:", "rendered:")), child.stdout


@pytest.mark.parametrize("index", [-1, 4, 2**40])
def test_triangle_index_out_of_range(index):
    v, t = square()
    t[1, 2] = index
    with pytest.raises(ValueError, match=rf"mesh 'floor': triangle index {index} out of range "
                                         r"\[0, 4\)"):
        fx.Scene().add_mesh(v, t, name="floor")


@pytest.mark.parametrize("vertices, message", [
    (np.zeros((4, 2)), r"vertices must have shape \(N, 3\), got \(4, 2\)"),
    (np.zeros(12), r"vertices must have shape \(N, 3\), got \(12,\)"),
    (np.zeros((4, 3, 1)), r"vertices must have shape \(N, 3\), got \(4, 3, 1\)"),
])
def test_vertices_wrong_shape(vertices, message):
    _, t = square()
    with pytest.raises(ValueError, match=r"mesh 'floor': " + message):
        fx.Scene().add_mesh(vertices, t, name="floor")


@pytest.mark.parametrize("triangles, message", [
    (np.zeros((2, 4), dtype=np.int64), r"triangles must have shape \(M, 3\), got \(2, 4\)"),
    (np.array([0, 1, 2, 0, 2, 3]), r"triangles must have shape \(M, 3\), got \(6,\)"),
])
def test_triangles_wrong_shape(triangles, message):
    v, _ = square()
    with pytest.raises(ValueError, match=r"mesh 'floor': " + message):
        fx.Scene().add_mesh(v, triangles, name="floor")


@pytest.mark.parametrize("dtype", [np.float64, np.float32, bool, str])
def test_triangles_wrong_dtype(dtype):
    v, t = square()
    with pytest.raises(TypeError, match=r"mesh 'floor': triangles must be an integer array, "
                                        r"got dtype"):
        fx.Scene().add_mesh(v, t.astype(dtype), name="floor")


@pytest.mark.parametrize("dtype", [np.complex128, str, object, bool])
def test_vertices_wrong_dtype(dtype):
    v, t = square()
    with pytest.raises(TypeError, match=r"mesh 'floor': vertices must be a numeric array, "
                                        r"got dtype"):
        fx.Scene().add_mesh(v.astype(dtype), t, name="floor")


@pytest.mark.parametrize("portal", [np.array([1]), np.array([1, 1, 1]), np.array([[1, 1]]),
                                    np.array(1)])
def test_portal_wrong_length(portal):
    v, t = square()
    with pytest.raises(ValueError, match=r"mesh 'floor': portal must have shape \(M,\) = "
                                         r"\(2,\), got"):
        fx.Scene().add_mesh(v, t, portal=portal, name="floor")


@pytest.mark.parametrize("tag", [-1, 4, 7])
def test_portal_tag_out_of_range(tag):
    v, t = square()
    with pytest.raises(ValueError, match=rf"mesh 'floor': portal tags must be 0 none, 1 window, "
                                         rf"2 door or 3 opening, got {tag}"):
        fx.Scene().add_mesh(v, t, portal=np.array([0, tag]), name="floor")


def test_portal_float_tags():
    v, t = square()
    with pytest.raises(TypeError, match=r"mesh 'floor': portal must be an integer array"):
        fx.Scene().add_mesh(v, t, portal=np.array([1.0, 1.0]), name="floor")


def test_rejected_mesh_leaves_scene_unchanged():
    """A refused add_mesh adds nothing, so the scene stays usable."""
    scene = tiny_scene()
    v, t = square()
    t[0, 0] = 99
    with pytest.raises(ValueError, match="out of range"):
        scene.add_mesh(v, t, name="bad")
    assert scene.triangle_count == 2 and scene.vertex_count == 4
    assert len(scene.materials) == 1 and len(scene.meshes) == 1
    session = fx.Session(scene, camera=tiny_camera(), rays_per_pass=1024)
    session.run(passes=1)
    assert np.isfinite(session.luminance()).all()


def test_degenerate_triangles_dropped_with_warning():
    """Zero-area triangles (repeated index, collinear points) are dropped with a warning that
    says how many; the rest of the mesh renders."""
    v, t = square()
    v = np.vstack([v, [[2, 0, 0], [3, 0, 0]]])  # 4, 5: collinear with vertex 1
    t = np.vstack([t, [[0, 0, 1], [1, 4, 5]]])
    scene = fx.Scene()
    with pytest.warns(UserWarning, match=r"mesh 'floor': 2 degenerate \(zero-area\) triangles "
                                         r"dropped"):
        scene.add_mesh(v, t, portal=np.array([0, 0, 1, 3]), name="floor")
    assert scene.triangle_count == 2
    assert list(scene.portal_tags) == [0, 0]
    scene.sky = fx.Sky.uniform(1000)
    session = fx.Session(scene, camera=tiny_camera(), sensors=tiny_sensors(), rays_per_pass=4096)
    session.run(passes=2)
    assert np.isfinite(session.luminance()).all() and session.luminance().mean() > 0
    assert session.illuminance()[0] > 0


def test_triangles_degenerate_in_float32_dropped_with_warning():
    """The scene stores float32 vertices: a triangle whose corners coincide after that rounding
    has zero area in the scene and must be dropped and warned about like any other."""
    v, t = square()
    v = np.vstack([v, [[1, 1, 1], [1 + 1e-9, 1, 1], [1, 1 + 1e-9, 1]]])
    t = np.vstack([t, [[4, 5, 6]]])
    scene = fx.Scene()
    with pytest.warns(UserWarning, match=r"1 degenerate \(zero-area\) triangles dropped"):
        scene.add_mesh(v, t, name="floor")
    assert scene.triangle_count == 2


def test_all_triangles_degenerate_is_an_empty_scene():
    v, _ = square()
    scene = fx.Scene()
    with pytest.warns(UserWarning, match="degenerate"):
        scene.add_mesh(v, np.array([[0, 0, 1], [2, 2, 2]]), name="floor")
    scene.sky = fx.Sky.uniform(1000)
    with pytest.raises(ValueError, match=r"scene is empty"):
        fx.Session(scene, sensors=tiny_sensors())


# ---- scene, session ---------------------------------------------------------------------

def test_empty_scene():
    with pytest.raises(ValueError, match=r"scene is empty: add at least one mesh"):
        fx.Session(fx.Scene(), sensors=tiny_sensors())


def test_session_without_camera_or_sensors():
    with pytest.raises(ValueError, match=r"session needs a camera or sensors"):
        fx.Session(tiny_scene())
    with pytest.raises(ValueError, match=r"session needs a camera or sensors"):
        fx.Session(tiny_scene(), sensors=fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3))))


@pytest.mark.parametrize("name", ["bogus", "Uniform", ""])
def test_unknown_emission(name):
    with pytest.raises(ValueError, match=rf"unknown emission '{name}': choose uniform, portal, "
                                         r"adaptive or portal\+adaptive"):
        fx.Session(tiny_scene(), camera=tiny_camera(), emission=name)


@pytest.mark.parametrize("fraction", [-0.1, 1.5, float("nan"), float("inf")])
def test_defensive_outside_unit_interval(fraction):
    with pytest.raises(ValueError, match=r"defensive fraction must be in \[0, 1\]"):
        fx.Session(tiny_scene(), camera=tiny_camera(), defensive=fraction)


def test_run_negative_passes():
    session = fx.Session(tiny_scene(), camera=tiny_camera(), rays_per_pass=1024)
    with pytest.raises(ValueError, match=r"passes must be >= 0"):
        session.run(passes=-1)
    with pytest.raises(ValueError, match=r"seconds must be >= 0"):
        session.run(seconds=-1.0)
    # The session itself is still fine.
    assert session.stats()["passes"] == 0
    assert session.run(passes=1)
    assert session.stats()["passes"] == 1


# ---- sky, sun, camera, sensors -----------------------------------------------------------

THETA = np.array([0.0, 45.0, 90.0])
PHI = np.array([0.0, 90.0, 180.0, 270.0])


def test_sky_table_valid():
    sky = fx.Sky.table(THETA, PHI, np.full((3, 4), 1000.0))
    assert sky.horizontal_illuminance == pytest.approx(np.pi * 1000, rel=1e-4)


@pytest.mark.parametrize("bad, message", [
    (-1.0, r"sky table luminance must be finite and non-negative, got -1"),
    (np.nan, r"sky table luminance must be finite and non-negative, got nan"),
    (np.inf, r"sky table luminance must be finite and non-negative, got inf"),
])
def test_sky_table_bad_values(bad, message):
    lum = np.full((3, 4), 1000.0)
    lum[1, 2] = bad
    with pytest.raises(ValueError, match=message):
        fx.Sky.table(THETA, PHI, lum)


@pytest.mark.parametrize("shape", [(4, 3), (3, 5), (12,), (3, 4, 1)])
def test_sky_table_bad_shape(shape):
    with pytest.raises(ValueError, match=r"sky table luminance must have shape \(len\(theta\), "
                                         r"len\(phi\)\) = \(3, 4\)"):
        fx.Sky.table(THETA, PHI, np.full(shape, 1000.0))


@pytest.mark.parametrize("theta", [[0.0, 45.0, 80.0], [10.0, 45.0, 90.0], [0.0, 45.0, 100.0],
                                   [0.0, 50.0, 45.0, 90.0]])
def test_sky_table_bad_theta(theta):
    theta = np.array(theta)
    with pytest.raises(ValueError, match=r"sky table theta"):
        fx.Sky.table(theta, PHI, np.full((len(theta), 4), 1000.0))


def test_sky_table_bad_dtype():
    with pytest.raises(TypeError, match=r"sky table luminance must be a numeric array"):
        fx.Sky.table(THETA, PHI, np.full((3, 4), "1000"))


@pytest.mark.parametrize("elevation", [-5.0, 0.0])
def test_sun_below_horizon(elevation):
    with pytest.raises(ValueError, match=r"sun is below the horizon"):
        fx.Sun(elevation, 180, 80000)


def test_cie_sky_non_finite_scale():
    """An infinite illuminance or a NaN azimuth must not make an infinite or NaN sky."""
    with pytest.raises(ValueError, match=r"(?i)horizontal_illuminance|finite"):
        fx.Sky.cie(12, 40, 200, horizontal_illuminance=float("inf"))
    with pytest.raises(ValueError, match=r"(?i)azimuth"):
        fx.Sky.cie(12, 40, float("nan"), horizontal_illuminance=10000)


@pytest.mark.parametrize("width, height", [(0, 480), (640, 0), (-1, 10)])
def test_camera_zero_film(width, height):
    with pytest.raises(ValueError, match=r"camera film must have positive size, got "
                                         rf"{width} x {height}"):
        fx.Camera((0, 0, 1), (0, 1, 1), width=width, height=height)


@pytest.mark.parametrize("up, message", [((0, 0, 0), r"camera up must not be \(0, 0, 0\)"),
                                         ((0, 2, 0), r"camera up is parallel to the view")])
def test_camera_up_of_zero_length_or_along_the_view(up, message):
    with pytest.raises(ValueError, match=message):
        fx.Camera((0, 0, 1), (0, 1, 1), up=up, width=4, height=3)
    fx.Camera((0, 0, 1), (0, 1, 1), up=(0, 0, 1e-12), width=4, height=3)  # tiny, but an up


def test_sensor_normal_of_zero_length():
    points = np.array([[0.5, 0.5, 0.0], [0.2, 0.2, 0.0]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match=r"sensor 1 has a normal of zero length"):
        fx.Sensors(points, normals)


@pytest.mark.parametrize("n_points, n_normals", [(2, 1), (1, 3), (0, 1)])
def test_sensor_count_mismatch(n_points, n_normals):
    points = np.zeros((n_points, 3))
    normals = np.tile([0.0, 0.0, 1.0], (n_normals, 1))
    with pytest.raises(ValueError, match=rf"sensors need as many normals as points "
                                         rf"\({n_points} points, {n_normals} normals\)"):
        fx.Sensors(points, normals)


def test_sensor_arrays_wrong_shape():
    with pytest.raises(ValueError, match=r"sensor points must have shape \(N, 3\), got \(3,\)"):
        fx.Sensors(np.zeros(3), np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"sensor normals must have shape \(N, 3\), got \(1, 2\)"):
        fx.Sensors(np.zeros((1, 3)), np.zeros((1, 2)))


# ---- measurement region -------------------------------------------------------------------

@pytest.mark.parametrize("region", [(0, 0, 5, 3), (0, 0, 4, 4), (2, 1, 9, 2)])
def test_region_outside_film(region):
    scene = tiny_scene()
    scene.camera = tiny_camera(4, 3)
    with pytest.raises(ValueError, match=r"region extends beyond the camera film"):
        scene.region = region
    assert scene.region is None  # the refused region was not kept
    scene.region = (0, 0, 4, 3)  # the whole film is fine
    assert scene.region == (0, 0, 4, 3) or list(scene.region) == [0, 0, 4, 3]


@pytest.mark.parametrize("region", [(-1, 0, 2, 2), (2, 0, 2, 2), (0, 2, 3, 1)])
def test_region_malformed(region):
    scene = tiny_scene()
    with pytest.raises(ValueError, match=r"region must be \(x0, y0, x1, y1\)"):
        scene.region = region


def test_region_outside_film_of_camera_set_later(tmp_path):
    """A region set first and a smaller camera set afterwards: the combination is outside the
    film, and must be refused before a scene file that load_scene rejects is written."""
    scene = tiny_scene()
    scene.region = (0, 0, 100, 100)
    path = tmp_path / "late.fenestra.json"
    with pytest.raises((ValueError, RuntimeError), match=r"region"):
        scene.camera = tiny_camera(4, 3)
        scene.save(str(path))


@pytest.mark.parametrize("exposure", [-1.0, float("nan"), float("inf")])
def test_save_with_a_negative_or_non_finite_exposure(tmp_path, exposure):
    session = fx.Session(tiny_scene(), camera=tiny_camera(), seed=1, rays_per_pass=256)
    session.run(passes=1)
    path = tmp_path / "out.png"
    with pytest.raises(ValueError, match=r"exposure must be a finite number >= 0"):
        session.save(str(path), exposure=exposure)
    assert not path.exists()


# ---- scene files --------------------------------------------------------------------------

def test_load_missing_file(tmp_path):
    path = tmp_path / "nowhere.fenestra.json"
    with pytest.raises(RuntimeError, match=r"scene file '.*nowhere\.fenestra\.json': file does "
                                           r"not exist"):
        fx.load_scene(str(path))


def test_load_directory(tmp_path):
    with pytest.raises(RuntimeError, match=r"is a directory, not a file"):
        fx.load_scene(str(tmp_path))


@pytest.mark.parametrize("content", [bytes(range(256)) * 4, b"", b"\x00\x00\x00",
                                     b'{"format": "fenestra-scene", "version": 1'])
def test_load_garbage(tmp_path, content):
    path = tmp_path / "garbage.fenestra.json"
    path.write_bytes(content)
    with pytest.raises(RuntimeError, match=r"scene file '.*garbage\.fenestra\.json': not valid "
                                           r"JSON"):
        fx.load_scene(str(path))


def test_load_json_that_is_not_a_scene(tmp_path):
    path = tmp_path / "other.json"
    path.write_text('{"hello": "world"}')
    with pytest.raises(RuntimeError, match=r"not a Fenestra scene"):
        fx.load_scene(str(path))


def test_load_wrong_version(saved_scene):
    path, _ = saved_scene
    doc = json.loads(path.read_text())
    assert doc["version"] == fx._core.SCENE_FILE_VERSION
    doc["version"] = 99
    path.write_text(json.dumps(doc))
    with pytest.raises(RuntimeError, match=r"scene file version 99 is not supported; this build "
                                           r"supports version 1"):
        fx.load_scene(str(path))


@pytest.mark.parametrize("keep", [0.0, 0.1, 0.5, 0.9])
def test_load_truncated_sidecar(saved_scene, keep):
    path, sidecar = saved_scene
    data = sidecar.read_bytes()
    sidecar.write_bytes(data[:int(len(data) * keep)] if keep else b"")
    with pytest.raises(RuntimeError, match=r"binary sidecar '.*room\.fenestra\.bin' is too short "
                                           r"for array"):
        fx.load_scene(str(path))


def test_load_missing_sidecar(saved_scene):
    path, sidecar = saved_scene
    os.remove(sidecar)
    with pytest.raises(RuntimeError, match=r"binary sidecar '.*room\.fenestra\.bin' is missing"):
        fx.load_scene(str(path))

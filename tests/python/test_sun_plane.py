"""Sun on a large Lambertian plane, seen by the camera.

Only the sun lights the scene (no sky), so every pixel is the radiance of a Lambertian surface
under a parallel beam: L = rho * E_n * cos(incidence) / pi, the same for every pixel. The light
reaches the camera only through forward rays from the sun and their camera connections (the
camera's own direct gather sees no emitter), so this checks the sun's emission weights, the
first diffuse vertex and the pixel-importance factor of the camera connection.

The plane (6 x 6 m) is much larger than the camera footprint (2 x 1.5 m from 2 m away), so every
pixel sees it, but small enough that a useful share (~3%) of the rays emitted over the scene's
bounding disk lands in the footprint.
"""
import math

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

E_N = 80_000.0  # sun normal illuminance, lux
SUN_ELEVATION = 40.0
PLANE_SIZE = 6.0
CAMERA_DISTANCE = 2.0
WIDTH, HEIGHT = 24, 18
FOV = 2 * math.degrees(math.atan(0.5))  # 2 m wide footprint from 2 m away


def sun_vector(elevation, azimuth):
    """DESIGN.md convention: azimuth clockwise from north (+y), east is +x."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])


def render_plane(reflectance, normal, sun_azimuth, rays_per_pass, passes, seed=1):
    """A square plane through the origin with the given unit normal, lit by the sun only, and a
    camera on the normal 2 m away looking straight at it."""
    n = np.asarray(normal, dtype=float)
    u = np.cross([0.0, 1.0, 0.0], n)
    if np.linalg.norm(u) < 1e-9:
        u = np.array([1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    u, v = u * PLANE_SIZE, v * PLANE_SIZE
    scene = fx.Scene()
    vertices, triangles = geometry.rectangle(-(u + v) / 2, u, v)
    scene.add_mesh(vertices, triangles, material=fx.Diffuse(reflectance), name="plane")
    scene.sky = None
    scene.sun = fx.Sun(SUN_ELEVATION, sun_azimuth, E_N)
    up = (0, 1, 0) if abs(n[2]) > 0.99 else (0, 0, 1)  # up must not be parallel to the view
    camera = fx.Camera(tuple(CAMERA_DISTANCE * n), (0, 0, 0), up=up, fov=FOV,
                       width=WIDTH, height=HEIGHT)
    session = fx.Session(scene, camera=camera, emission="uniform", seed=seed,
                         rays_per_pass=rays_per_pass)
    session.run(passes=passes)
    return session


def test_horizontal_plane_every_pixel():
    """Grey plane (rho = 0.5), sun at 40 deg: reference L = rho E_n sin(40) / pi = 8184 cd/m2.

    The mean over the 432 pixels must be within 1% (tolerance from the issue; its estimated
    standard error is ~0.15%). Each pixel must agree with the reference within its own estimated
    error: with z = (pixel - ref) / sigma_pixel, all |z| < 5 (a Gaussian exceeds that with
    probability 2.5e-4 over 432 pixels) and mean(z^2) within 4 standard errors, 4 sqrt(2/N), of
    1, which also checks that luminance_error() is the right size. 16.8M rays give ~1300 hits
    per pixel, plenty for Gaussian statistics.
    """
    session = render_plane(0.5, (0, 0, 1), 180.0, rays_per_pass=1 << 20, passes=16)
    ref = 0.5 * E_N * math.sin(math.radians(SUN_ELEVATION)) / math.pi
    lum = session.luminance().astype(np.float64)
    err = session.luminance_error().astype(np.float64)
    assert lum.shape == (HEIGHT, WIDTH)
    assert np.all(err > 0), "every pixel must have received forward-ray hits"

    mean_error = np.sqrt(np.mean(err ** 2) / lum.size)
    assert mean_error / ref < 0.0025, "too few rays for a 1% check"
    assert lum.mean() == pytest.approx(ref, rel=0.01)

    z = (lum - ref) / err
    n = z.size
    assert np.max(np.abs(z)) < 5, f"worst pixel z = {z.flat[np.argmax(np.abs(z))]:.2f}"
    assert abs(np.mean(z ** 2) - 1) < 4 * math.sqrt(2 / n), f"mean z^2 = {np.mean(z ** 2):.3f}"


def test_horizontal_plane_rgb_reflectance():
    """RGB plane rho = (0.2, 0.5, 0.8): each channel of image() averaged over the frame must be
    rho_c E_n sin(40) / pi within 1% (the issue's tolerance; the estimated standard error of the
    mean is ~0.2%, checked below)."""
    rho = np.array([0.2, 0.5, 0.8])
    session = render_plane(tuple(rho), (0, 0, 1), 180.0, rays_per_pass=1 << 20, passes=8)
    ref = rho * E_N * math.sin(math.radians(SUN_ELEVATION)) / math.pi
    image = session.image().astype(np.float64)
    assert image.shape == (HEIGHT, WIDTH, 3)

    lum = session.luminance().astype(np.float64)
    err = session.luminance_error().astype(np.float64)
    # Every hit carries the same colour, so each channel has the luminance's relative error.
    assert np.sqrt(np.mean(err ** 2) / lum.size) / lum.mean() < 0.0025, "too few rays"

    means = image.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(means, ref, rtol=0.01)


def test_tilted_plane_sun_azimuth():
    """Grey plane (rho = 0.5) facing east, tilted 30 deg; sun at 40 deg elevation, azimuth 135
    (south-east). Reference L = rho E_n (n . s) / pi with s from DESIGN.md's convention (azimuth
    clockwise from north): n . s = 0.828, whereas a counter-clockwise azimuth would give 0.286.
    The frame mean must be within 1% (estimated standard error ~0.2%)."""
    tilt = math.radians(30.0)
    normal = np.array([math.sin(tilt), 0.0, math.cos(tilt)])
    session = render_plane(0.5, normal, 135.0, rays_per_pass=1 << 20, passes=8)
    cos_incidence = float(normal @ sun_vector(SUN_ELEVATION, 135.0))
    ref = 0.5 * E_N * cos_incidence / math.pi
    lum = session.luminance().astype(np.float64)
    err = session.luminance_error().astype(np.float64)
    assert np.all(err > 0), "every pixel must have received forward-ray hits"
    assert np.sqrt(np.mean(err ** 2) / lum.size) / ref < 0.0025, "too few rays for a 1% check"
    assert lum.mean() == pytest.approx(ref, rel=0.01)

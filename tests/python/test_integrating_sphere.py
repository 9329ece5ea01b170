"""Integrating sphere: a closed Lambertian sphere of radius R and reflectance rho with a small
emitting patch of flux Phi in its wall.

On a sphere the direct illuminance from any patch of the wall is the same at every point of the
wall, Phi / (4 pi R^2), and so is each order of interreflection, rho^k times that. So a sensor on
the wall, facing the centre, reads

    E = Phi / (4 pi R^2 (1 - rho))          (direct plus all interreflections).

The light reaches the sensors through the emitter's direct connection and through many forward
bounces (mean path length 1 / (1 - rho)) with Russian roulette, each connected to the sensors.

The wall is an icosphere with 5120 facets (subdivision 4). Its facet error, estimated for
sensors more than 60 deg from the patch by a radiosity solve on the actual facets and by
quadrature of the direct part, is at most ~0.5% (the facets' area is 0.12% short of the
sphere's), well below the 2% tolerance of the issue.
"""
import functools
import math

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

R = 2.0
SUBDIVISIONS = 4
LUMINANCE = 10_000.0  # cd/m2 of the patch, on both sides
PATCH_AXIS = np.array([0.0, 0.0, 1.0])  # the patch is the fan of facets around the vertex here
SENSOR_DIRECTIONS = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, -1),
                     (0.6, 0.6, -0.5), (-0.5, 0.3, -0.8), (0.3, -0.8, 0.3)]
MIN_SENSOR_ANGLE = 60.0  # degrees from the patch: the facet error is largest near the emitter


@functools.lru_cache(maxsize=None)
def sphere_layout():
    """The icosphere, the patch (all facets around the vertex nearest PATCH_AXIS), and one
    sensor facet per SENSOR_DIRECTIONS (the facet whose centroid is nearest that direction)."""
    vertices, triangles = geometry.icosphere((0, 0, 0), R, SUBDIVISIONS)
    corners = vertices[triangles]
    centroids = corners.mean(axis=1)
    areas = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                          corners[:, 2] - corners[:, 0]), axis=1)
    apex = int(np.argmax(vertices @ PATCH_AXIS))
    patch = np.any(triangles == apex, axis=1)
    assert 5 <= patch.sum() <= 6

    directions = centroids / np.linalg.norm(centroids, axis=1)[:, None]
    sensor_facets = []
    for d in SENSOR_DIRECTIONS:
        d = np.asarray(d, dtype=float) / np.linalg.norm(d)
        f = int(np.argmax(directions @ d))
        angle = math.degrees(math.acos(np.clip(directions[f] @ PATCH_AXIS, -1, 1)))
        assert not patch[f] and angle > MIN_SENSOR_ANGLE
        sensor_facets.append(f)
    points = centroids[sensor_facets]
    normals = -points / np.linalg.norm(points, axis=1)[:, None]  # facing the centre
    return vertices, triangles, patch, float(areas[patch].sum()), points, normals


def render_sphere(rho, rays_per_pass, passes, seed=3, guiding=False, learned_roulette=True):
    vertices, triangles, patch, patch_area, points, normals = sphere_layout()
    scene = fx.Scene()
    scene.add_mesh(vertices, triangles[~patch], material=fx.Diffuse(rho), name="wall")
    # Same reflectance as the wall, so the patch is not a hole in the sphere.
    scene.add_mesh(vertices, triangles[patch], material=fx.Emitter(LUMINANCE, reflectance=rho),
                   name="patch")
    scene.sky = None
    scene.sun = None
    session = fx.Session(scene, sensors=fx.Sensors(points, normals), emission="uniform",
                         seed=seed, rays_per_pass=rays_per_pass, guiding=guiding,
                         learned_roulette=learned_roulette)
    session.run(passes=passes)
    # The patch emits from both sides; only the inner side's flux pi L A stays in the sphere.
    flux = math.pi * LUMINANCE * patch_area
    return session, flux


def assert_sensors_read(session, ref):
    """Every sensor within 2% of ref (the issue's tolerance, which covers the ~0.5% facet
    error), with an estimated standard error below 0.5% so the check is meaningful."""
    e, sigma = session.illuminance(), session.illuminance_error()
    assert np.all(sigma / ref < 0.005), f"relative sigma {sigma / ref}"
    np.testing.assert_allclose(e, ref, rtol=0.02)


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_integrating_sphere(rho):
    """Every wall sensor reads Phi / (4 pi R^2 (1 - rho)) within 2% (the issue's tolerance,
    which covers the ~0.5% facet error), with an estimated standard error below 0.5% so the
    check is meaningful."""
    session, flux = render_sphere(rho, rays_per_pass=1 << 18, passes=2)
    ref = flux / (4 * math.pi * R ** 2 * (1 - rho))
    assert_sensors_read(session, ref)


def test_integrating_sphere_direct_only():
    """Diagnostic for the cases above: with rho = 0 only the emitter's direct light reaches the
    sensors, Phi / (4 pi R^2), within 2% (same facet budget), sigma below 0.5%. A failure here
    and not above points at the emitter-to-sensor connection rather than the bounces."""
    session, flux = render_sphere(0.0, rays_per_pass=1 << 18, passes=1)
    ref = flux / (4 * math.pi * R ** 2)
    assert_sensors_read(session, ref)

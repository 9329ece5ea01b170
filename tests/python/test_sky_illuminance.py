"""Unobstructed illuminance from the sky at a sensor, against closed-form references.

The scene is one small black square 10 m below the sensor, facing up: a scene cannot be empty,
and this one blocks nothing of the upper hemisphere and reflects nothing. So every lux the
sensor reads is the direct sky component gathered by the session's sky sampling, and it must
equal the sky's unobstructed illuminance.

Tolerances: 0.5% relative (the issue's figure for these references). Each test also checks the
estimate is within 4 estimated standard errors of the reference, and that the sampling budget
makes 4 sigma smaller than the 0.5% band, so the 0.5% check is meaningful and not luck.
"""
import math

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

REL_TOL = 0.005  # the tolerance
N_SIGMA = 4.0

# The uniform sky is one table cell, sampled uniformly in solid angle, so one sample of a
# tilted sensor has a relative spread of about 1.3; 16384 x 128 samples give sigma ~ 0.09%.
SKY_SAMPLES = 16384
DIRECT_PASSES = 128


def _scene(sky):
    scene = fx.Scene()
    v, t = geometry.rectangle((-0.5, -0.5, -10.0), (1, 0, 0), (0, 1, 0))  # normal +z
    scene.add_mesh(v, t, material=fx.Black(), name="ground")
    scene.sky = sky
    scene.sun = None
    return scene


def _measure(sky, normals):
    """Illuminance and its standard error at sensors at the origin with the given normals."""
    normals = np.asarray(normals, dtype=np.float64)
    points = np.zeros_like(normals)
    session = fx.Session(_scene(sky), sensors=fx.Sensors(points, normals), seed=11, threads=2,
                         rays_per_pass=256, sky_samples=SKY_SAMPLES, direct_passes=DIRECT_PASSES)
    session.run(passes=DIRECT_PASSES)
    return session.illuminance(), session.illuminance_error()


def _check(measured, sigma, reference, what):
    rel = measured / reference - 1
    print(f"{what}: {measured:.4f} lux vs {reference:.4f} (rel {rel:+.3%}, sigma "
          f"{sigma / reference:.3%})")
    assert abs(rel) <= REL_TOL, f"{what}: {measured} lux, expected {reference} within 0.5%"
    if sigma > 0:
        assert abs(measured - reference) <= N_SIGMA * sigma, (
            f"{what}: {measured} lux is {abs(measured - reference) / sigma:.1f} sigma "
            f"(sigma {sigma}) from {reference}")
    # The budget must resolve the tolerance, or the 0.5% check proves little.
    assert N_SIGMA * sigma <= REL_TOL * reference, f"{what}: sigma {sigma} too large"


@pytest.fixture(scope="module")
def uniform_sky_result():
    luminance = 1000.0
    e, err = _measure(fx.Sky.uniform(luminance), [(0, 0, 1), (0, -1, 0)])
    return luminance, e, err


def test_uniform_sky_horizontal(uniform_sky_result):
    """Uniform sky of luminance L: E_hz = ∫ L cos θ dω = πL (closed form)."""
    luminance, e, err = uniform_sky_result
    _check(e[0], err[0], math.pi * luminance, "uniform sky, horizontal")


def test_uniform_sky_vertical_south(uniform_sky_result):
    """Uniform sky, sensor facing south (normal horizontal): it sees half the sky dome and a
    black ground, so E = πL/2 (closed form)."""
    luminance, e, err = uniform_sky_result
    _check(e[1], err[1], math.pi * luminance / 2, "uniform sky, vertical facing south")


def test_traditional_overcast_by_zenith_luminance():
    """Traditional CIE overcast (type 16, Moon & Spencer) scaled by zenith luminance Lz:
    L(Z) = Lz (1 + 2 cos Z) / 3 integrates to E_hz = 7πLz/9 (CIE_SKIES.md)."""
    lz = 1000.0
    sky = fx.Sky.cie(16, 60, 180, zenith_luminance=lz)
    e, err = _measure(sky, [(0, 0, 1)])
    _check(e[0], err[0], 7 * math.pi * lz / 9, "CIE 16 by Lz, horizontal")


@pytest.mark.parametrize("sun_azimuth", [180.0, 225.0])
def test_clear_sky_by_horizontal_illuminance(sun_azimuth):
    """CIE type 12 (clear sky), sun at 60° elevation, scaled to horizontal illuminance E: an
    unobstructed horizontal sensor must read E (the definition of the scaling)."""
    e_hz = 10000.0
    sky = fx.Sky.cie(12, 60, sun_azimuth, horizontal_illuminance=e_hz)
    e, err = _measure(sky, [(0, 0, 1)])
    _check(e[0], err[0], e_hz, f"CIE 12, sun azimuth {sun_azimuth:g}, horizontal")


@pytest.mark.parametrize("sky_type, sun_azimuth", [(12, 180.0), (12, 225.0), (16, 180.0),
                                                    (1, 180.0), (2, 225.0)])
def test_sky_horizontal_illuminance_property(sky_type, sun_azimuth):
    """Sky.horizontal_illuminance and Sky.illuminance((0, 0, 1)) are the same integral, so they
    must agree to rounding (1e-9); scaled by E, both must give E to rounding, since the table
    is scaled by its own integral."""
    e_hz = 10000.0
    sky = fx.Sky.cie(sky_type, 60, sun_azimuth, horizontal_illuminance=e_hz)
    assert sky.horizontal_illuminance == pytest.approx(sky.illuminance((0, 0, 1)), rel=1e-9)
    assert sky.horizontal_illuminance == pytest.approx(e_hz, rel=1e-9)

"""CIE 171:2006 test case 5.9: sky component under an unglazed roof opening, black interior.

A 4 x 4 x 3 m room (x, y in [0, 4], z in [0, 3]) with every surface black, and a square roof
opening centred in the roof: 1 x 1 m, or 4 x 4 m (no roof at all). Sky only (no sun source):
CIE general skies with the sun due south at 60° elevation, scaled to E_hz. Floor points at
x = 2 from y = 3.75 (G, north) to y = 0.25 (N, next to the south wall). The sky component is
SC = E_point / E_hz x 100.

Tolerance: 2% relative, the issue's figure for the published values (they are quoted to 2-3
significant figures). The sampling budget keeps the estimated standard error at or below 0.4%,
asserted too, so a pass is not luck. Alongside each value the test prints an independent
brute-force integral of the analytic CIE formula over the opening (geometry check).
"""
import functools
import math

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

REL_TOL = 0.02  # CIE 171 comparison tolerance from the issue
MAX_REL_SIGMA = 0.004  # the budget must resolve the tolerance with room to spare

ROOM, HEIGHT = 4.0, 3.0
E_HZ = 10000.0
SUN_ELEVATION, SUN_AZIMUTH = 60.0, 180.0
LABELS = "GHIJKLMN"
Y = np.array([3.75, 3.25, 2.75, 2.25, 1.75, 1.25, 0.75, 0.25])

# Direct sky: 16384 directions per sensor per pass over 64 passes gives sigma <= 0.25% at the
# darkest point (N under the 1 x 1 opening, clear sky); about 5 s for the four cases on 2 cores.
SKY_SAMPLES = 16384
DIRECT_PASSES = 64

PUBLISHED = {  # (opening side m, CIE sky type): {point: SC %}
    (1.0, 1): {"G": 2.33, "J": 4.29, "N": 2.33},
    (1.0, 12): {"G": 5.72, "J": 3.97, "N": 0.96},
    (4.0, 1): {"G": 31.87, "J": 43.35, "N": 31.87},
    (4.0, 2): {"G": 42.01, "J": 50.08, "N": 29.02},
}

# a, b, c, d, e of ISO 15469 (shared/CIE_SKIES.md), for the brute-force check only.
CIE_PARAMETERS = {1: (4.0, -0.70, 0, -1.0, 0.00), 2: (4.0, -0.70, 2, -1.5, 0.15),
                  12: (-1.0, -0.32, 10, -3.0, 0.45)}


def room_scene(opening):
    """Black floor, walls and roof; the roof has a centred square hole of side `opening`."""
    parts = [
        geometry.rectangle((0, 0, 0), (ROOM, 0, 0), (0, ROOM, 0)),  # floor
        geometry.rectangle((0, 0, 0), (ROOM, 0, 0), (0, 0, HEIGHT)),  # south wall, y = 0
        geometry.rectangle((0, ROOM, 0), (ROOM, 0, 0), (0, 0, HEIGHT)),  # north wall
        geometry.rectangle((0, 0, 0), (0, ROOM, 0), (0, 0, HEIGHT)),  # west wall, x = 0
        geometry.rectangle((ROOM, 0, 0), (0, ROOM, 0), (0, 0, HEIGHT)),  # east wall
    ]
    if opening < ROOM:
        lo, hi = (ROOM - opening) / 2, (ROOM + opening) / 2
        parts.append(geometry.rectangle((0, 0, HEIGHT), (ROOM, 0, 0), (0, ROOM, 0),
                                        holes=[(lo, lo, hi, hi)]))
    vertices, triangles = geometry.merge(*parts)
    scene = fx.Scene()
    scene.add_mesh(vertices, triangles, material=fx.Black(), name="room")
    return scene


def _relative_luminance(sky_type, v):
    """Analytic CIE general sky, L / Lz, for unit directions v (..., 3); +y north."""
    a, b, c, d, e = CIE_PARAMETERS[sky_type]
    zs = math.radians(90 - SUN_ELEVATION)
    az = math.radians(SUN_AZIMUTH)
    sun = np.array([math.sin(zs) * math.sin(az), math.sin(zs) * math.cos(az), math.cos(zs)])
    chi = np.arccos(np.clip(v @ sun, -1, 1))

    def indicatrix(x):
        return 1 + c * (np.exp(d * x) - math.exp(d * math.pi / 2)) + e * np.cos(x) ** 2

    def gradation(cos_z):
        return 1 + a * np.exp(b / cos_z)

    return indicatrix(chi) * gradation(v[..., 2]) / (indicatrix(zs) * gradation(1.0))


@functools.lru_cache(maxsize=None)
def _brute_force_e_hz(sky_type, m=600):
    """E_hz / Lz of the analytic sky, by the midpoint rule over the dome."""
    theta = (np.arange(m) + 0.5) / m * math.pi / 2
    phi = (np.arange(2 * m) + 0.5) / (2 * m) * 2 * math.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    v = np.stack([np.sin(t) * np.sin(p), np.sin(t) * np.cos(p), np.cos(t)], axis=-1)
    e_hz = np.sum(_relative_luminance(sky_type, v) * np.cos(t) * np.sin(t))
    return e_hz * (math.pi / 2 / m) * (2 * math.pi / (2 * m))


def brute_force_sc(sky_type, opening, y, n=400):
    """SC at floor point (2, y, 0) by midpoint integration of L cos θ dω over the opening:
    dω = h dA / r³ and cos θ = h / r, so E = ∫ L h² / r⁴ dA (converged to 1e-5 at n=400)."""
    lo = (ROOM - opening) / 2
    s = lo + (np.arange(n) + 0.5) / n * opening
    x, yy = np.meshgrid(s, s, indexing="ij")
    d = np.stack([x - 2.0, yy - y, np.full_like(x, HEIGHT)], axis=-1)
    r = np.linalg.norm(d, axis=-1)
    e_point = np.sum(_relative_luminance(sky_type, d / r[..., None]) * HEIGHT**2 / r**4)
    return 100 * e_point * (opening / n) ** 2 / _brute_force_e_hz(sky_type)


@pytest.mark.parametrize("opening, sky_type", list(PUBLISHED),
                         ids=[f"{o:g}x{o:g}-type{t}" for o, t in PUBLISHED])
def test_sky_component_roof_opening(opening, sky_type):
    """CIE 171:2006 case 5.9: SC at G..N within 2% of the published values (G, J, N), with
    the estimated standard error at most 0.4%."""
    scene = room_scene(opening)
    scene.sky = fx.Sky.cie(sky_type, SUN_ELEVATION, SUN_AZIMUTH, horizontal_illuminance=E_HZ)
    scene.sun = None
    points = np.stack([np.full(len(Y), 2.0), Y, np.zeros(len(Y))], axis=1)
    normals = np.tile([0.0, 0.0, 1.0], (len(Y), 1))
    session = fx.Session(scene, sensors=fx.Sensors(points, normals), seed=5, threads=2,
                         rays_per_pass=256, sky_samples=SKY_SAMPLES, direct_passes=DIRECT_PASSES)
    session.run(passes=DIRECT_PASSES)
    sc = 100 * session.illuminance() / E_HZ
    sigma = 100 * session.illuminance_error() / E_HZ

    published = PUBLISHED[(opening, sky_type)]
    failures = []
    print(f"\n{opening:g}x{opening:g} m opening, CIE type {sky_type}")
    for label, y, value, err in zip(LABELS, Y, sc, sigma):
        check = brute_force_sc(sky_type, opening, y)
        line = (f"  {label} y={y:.2f}: SC {value:.3f} (sigma {err / value:.2%}), "
                f"brute force {check:.3f}")
        if label in published:
            ref = published[label]
            rel = value / ref - 1
            line += f", published {ref:.2f} (rel {rel:+.2%})"
            if abs(rel) > REL_TOL:
                failures.append(f"{label}: SC {value:.3f} vs published {ref} ({rel:+.2%}); "
                                f"brute-force integral {check:.3f}")
            if err > MAX_REL_SIGMA * value:
                failures.append(f"{label}: sigma {err / value:.2%} above {MAX_REL_SIGMA:.1%}")
        print(line)
    assert not failures, "; ".join(failures)

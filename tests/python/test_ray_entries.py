"""Session.ray_entries(): per pixel, the fraction of emitted rays whose first diffuse vertex
(past any glass) the camera sees there, i.e. where the emission strategy sends its rays.

The scene is the daylit room (one glazed, tagged south window) seen from just inside the
window, looking north: every pixel sees the interior, so a ray can enter the image only
through the window. Its entries are counts of independent rays (neither `uniform` nor
`portal` learns): the frame total N out of n emitted rays is binomial, so the entry fraction
q = N/n has variance q(1 - q)/n, and every comparison below is within K of those sigmas.
"""
from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import fenestra as fx

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes/daylit_room/daylit_room.fenestra.json"
# Eye 0.4 m north of the window pane, looking at the north wall; the pane is behind it.
INSIDE = dict(position=(2.5, 0.4, 1.5), look_at=(2.5, 4.0, 1.0), fov=90.0, width=32, height=24)
RAYS_PER_PASS = 1 << 16
K = 4.0  # sigmas


def _session(emission: str, passes: int, defensive: float | None = None, seed: int = 1,
             scene=None):
    scene = scene if scene is not None else fx.load_scene(str(SCENE))
    camera = fx.Camera(INSIDE["position"], INSIDE["look_at"], fov=INSIDE["fov"],
                       width=INSIDE["width"], height=INSIDE["height"])
    s = fx.Session(scene, camera=camera, emission=emission, defensive=defensive, seed=seed,
                   threads=2, rays_per_pass=RAYS_PER_PASS)
    s.run(passes=passes)
    return s


def _fraction(s) -> tuple[float, float, int]:
    """(entry fraction q = N/n over the frame, its binomial sigma, N)."""
    n = s.stats()["rays_emitted"]
    count = int(round(float(s.ray_entries().astype(np.float64).sum()) * n))
    q = count / n
    return q, math.sqrt(q * (1 - q) / n), count


def test_entries_are_ray_counts_deterministic_and_at_most_one_per_ray():
    a, b = _session("portal", 2), _session("portal", 2)
    e = a.ray_entries()
    assert e.shape == (INSIDE["height"], INSIDE["width"]) and e.dtype == np.float32
    assert e.tobytes() == b.ray_entries().tobytes()  # same seed and threads: bit for bit
    n = a.stats()["rays_emitted"]
    counts = e.astype(np.float64) * n
    assert e.min() >= 0
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-3)  # whole rays per pixel
    # A ray enters once at most, and only a ray that added to the film does.
    assert e.sum() <= a.stats()["useful_fraction"] <= 1.0
    assert e.sum() > 0.05
    # An entry is a camera connection, so its pixel has light.
    assert np.all(a.luminance()[e > 0] > 0)
    assert _fraction(a)[0] != _fraction(_session("portal", 2, seed=2))[0]  # the seed matters


def test_portal_puts_far_more_rays_into_the_room_than_uniform():
    """Sun only, so that both strategies' rays that cross the pane are alike: one direction
    (the 0.53 degree disc) and a point uniform over the pane's projection. They then land in
    view with the same probability f (glass included). Every pure `portal` ray crosses the pane,
    so q_portal = f; a `uniform` ray crosses it with probability A_pane cos(theta) / A_disk
    (origins uniform on a disk across the direction, 1.001 times the scene's bounding-box
    half-diagonal in radius: LightSources), so q_uniform / q_portal is that ratio, about 1/180.
    Asserted on the log ratio within K sigmas, sigma^2 = (1 - q_p)/N_p + (1 - q_u)/N_u from
    the binomial counts."""
    scene = fx.load_scene(str(SCENE))
    scene.sky = None
    u, p = _session("uniform", 32, scene=scene), _session("portal", 2, defensive=0.0, scene=scene)
    (qu, _, nu), (qp, _, np_) = _fraction(u), _fraction(p)
    assert nu >= 1000, f"uniform: too few entries for the ratio to mean anything ({nu})"

    lo, hi = scene.vertices.min(axis=0), scene.vertices.max(axis=0)
    disk_area = math.pi * (1.001 * 0.5 * np.linalg.norm(hi - lo)) ** 2
    pane = scene.vertices[scene.triangles[scene.portal_tags == 1]]  # (triangles, 3, 3)
    normals = np.cross(pane[:, 1] - pane[:, 0], pane[:, 2] - pane[:, 0]) / 2  # area-weighted
    sun = scene.sun.direction
    projected = float(np.abs(normals @ np.asarray(sun)).sum())
    expected = projected / disk_area
    sigma_log = math.sqrt((1 - qp) / np_ + (1 - qu) / nu)
    assert abs(math.log((qu / qp) / expected)) < K * sigma_log, (qu, qp, expected, sigma_log)
    assert 1 / expected > 100  # what makes it "far more": under 1 m² of pane per 100 m² of disk


def test_entries_mix_with_the_defensive_fraction():
    """`portal` emits each ray from `uniform` with probability alpha, else through the
    portals: being counts of rays, not weights, the entry fractions mix the same way,
    q(alpha) = alpha q_uniform + (1 - alpha) q(0)."""
    qu, su, _ = _fraction(_session("uniform", 32))
    q0, s0, _ = _fraction(_session("portal", 2, defensive=0.0))
    for alpha in (0.1, 0.5):
        q, s, _ = _fraction(_session("portal", 2, defensive=alpha, seed=3))
        predicted = alpha * qu + (1 - alpha) * q0
        sigma = math.sqrt(s * s + (alpha * su) ** 2 + ((1 - alpha) * s0) ** 2)
        assert abs(q - predicted) < K * sigma, (alpha, q, predicted, sigma)

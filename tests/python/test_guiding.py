"""Guided diffuse bounces (`guiding=True`, core/transport/bounce_guide.h): exact on the
integrating sphere, in agreement with unguided rendering on the daylit room and on an inner
room while the guide is rebuilt between passes, and lower in error where light must pass a
narrow opening after a bounce (the gap under the inner room's door)."""
import math
import pathlib

import numpy as np
import pytest

import fenestra as fx
from test_adaptive import assert_sessions_agree
from test_integrating_sphere import R, assert_sensors_read, render_sphere
from test_portal import IR

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
DAYLIT_ROOM = ROOT / "scenes/daylit_room/daylit_room.fenestra.json"
INNER_ROOM = ROOT / "scenes/inner_room/inner_room.fenestra.json"


def test_guided_integrating_sphere_is_exact():
    """Every wall sensor reads Phi / (4 pi R^2 (1 - rho)) within 2%, σ below 0.5%, with every
    bounce after the first pass drawn from the learned guide."""
    rho = 0.8
    session, flux = render_sphere(rho, rays_per_pass=1 << 16, passes=8, guiding=True)
    state = session.stats()["emission_state"]
    assert state["guide_cells_guiding"] > 0, state
    ref = flux / (4 * math.pi * R ** 2 * (1 - rho))
    assert_sensors_read(session, ref)


@pytest.mark.parametrize("emission", ["uniform", "adaptive", "portal+adaptive"])
def test_guided_agrees_with_unguided_on_the_daylit_room(emission):
    """Region and every sensor within 4σ of unguided `uniform`. Under `portal+adaptive` the
    bounces outside, before the window, aim at it and the guide draws the others."""
    scene = fx.load_scene(str(DAYLIT_ROOM))
    runs = {}
    for guiding in (False, True):
        s = fx.Session(scene, emission="uniform" if not guiding else emission, seed=11,
                       rays_per_pass=1 << 16, guiding=guiding)
        s.run(passes=120)
        runs[guiding] = s
    assert runs[True].stats()["emission_state"]["guide_cells_guiding"] > 0
    assert_sessions_agree(runs[False], runs[True], scene.region, 0.03,
                          ("uniform", f"{emission} guided"))


def test_guided_agrees_with_portal_on_the_wide_gap_inner_room():
    """On the wide-gap, black-exterior inner room (tests/python/test_portal.py's `irwb`, where
    the estimates converge in a test's time), guided `adaptive` agrees with `portal` on the
    region and every sensor within 4σ, its guide rebuilt after every pass."""
    scene = IR.build(exterior_reflectance=0.0, ground=0.0, gap=IR.WIDE_GAP)
    runs = {}
    for label, emission, guiding in (("portal", "portal", False), ("guided", "adaptive", True)):
        s = fx.Session(scene, emission=emission, seed=9, rays_per_pass=1 << 17, guiding=guiding)
        s.run(passes=48)
        runs[label] = s
    assert_sessions_agree(runs["portal"], runs["guided"], scene.region, 0.05,
                          ("portal", "adaptive guided"))


def test_guiding_lowers_the_error_behind_the_gap():
    """All of the committed inner room's light passes the 2 cm gap after bouncing in the outer
    room, which no emission density can aim at: at the same number of rays, guided `adaptive`
    leaves the region's typical pixel less noisy than unguided, in each of four seeds.

    The statistic is the median over the region's pixels of the relative error estimate (4-9%
    of the pixels are still dark unguided, and count as infinitely noisy). Seeds 1-4 read
    0.56-0.61 unguided and 0.32-0.34 guided (ratios 0.55-0.58, session 25; 0.71-0.73 and
    0.38-0.43 when last recorded, in c8cce0e); with PCG32, before the
    generator changed, seeds 1-12 read ratios of 0.51-0.65. The region mean's error is not
    used: it is set by the few heaviest rays of a run, and its ratio swings from 0.2 to 5
    between sets of four seeds (docs/VALIDATION.md). The means are not compared either: in
    this many rays both are heavy-tailed; the agreement is checked above on the wide gap."""
    scene = fx.load_scene(str(INNER_ROOM))
    no_sensors = fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3)))
    x0, y0, x1, y1 = scene.region
    for seed in (1, 2, 3, 4):
        typical = {}
        for guiding in (False, True):
            # The fixed roulette both times: the bounces alone make the difference.
            s = fx.Session(scene, sensors=no_sensors, emission="adaptive", seed=seed,
                           rays_per_pass=1 << 17, guiding=guiding, learned_roulette=False)
            s.run(passes=60)
            lum = s.luminance()[y0:y1, x0:x1].astype(np.float64)
            err = s.luminance_error()[y0:y1, x0:x1].astype(np.float64)
            # A pixel no ray has reached yet is as noisy as can be.
            relative = np.divide(err, lum, out=np.full_like(lum, np.inf), where=lum > 0)
            typical[guiding] = float(np.median(relative))
        print(f"seed {seed}: median pixel relative error {typical}")
        assert typical[True] < 0.75 * typical[False], (seed, typical)


def test_guided_colours_a_surface_does_not_reflect_stay_finite():
    """Red light on pure green walls leaves a path with no flux: guided, it ends there, and no
    pixel or sensor turns NaN (the bounce's feedback would be infinite)."""
    from test_integrating_sphere import sphere_layout
    vertices, triangles, patch, _, points, normals = sphere_layout()
    centroids = vertices[triangles].mean(axis=1)
    green = (centroids[:, 0] > 0) & ~patch
    scene = fx.Scene()
    scene.add_mesh(vertices, triangles[green], material=fx.Diffuse((0.0, 0.9, 0.0)), name="green")
    scene.add_mesh(vertices, triangles[~green & ~patch], material=fx.Diffuse(0.7), name="white")
    scene.add_mesh(vertices, triangles[patch], material=fx.Emitter((10_000.0, 0.0, 0.0)),
                   name="red lamp")
    scene.sky = None
    scene.sun = None
    camera = fx.Camera((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), up=(0, 0, 1), fov=90, width=32,
                       height=32)
    s = fx.Session(scene, camera=camera, sensors=fx.Sensors(points, normals), seed=2,
                   rays_per_pass=1 << 17, guiding=True)
    s.run(passes=16)
    assert s.stats()["emission_state"]["guide_cells_guiding"] > 0
    assert np.all(np.isfinite(s.image())) and np.all(np.isfinite(s.illuminance()))
    assert np.all(s.illuminance() > 0)


@pytest.mark.parametrize("emission, guiding", [("adaptive", False), ("portal+adaptive", True)])
def test_learning_is_bit_identical_for_a_seed_and_thread_count(emission, guiding):
    """What the strategies and the guide learn is summed in chunk order, not thread order:
    three runs with the same seed on 2 threads give the same image and sensors bit for bit."""
    scene = fx.load_scene(str(DAYLIT_ROOM))
    outs = []
    for _ in range(3):
        s = fx.Session(scene, emission=emission, seed=4, threads=2, rays_per_pass=1 << 15,
                       guiding=guiding)
        s.run(passes=12)
        outs.append((s.luminance().tobytes(), s.illuminance().tobytes()))
    assert outs[0] == outs[1] == outs[2]

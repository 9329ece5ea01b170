"""Learned Russian roulette and splitting (`learned_roulette=True`, the default;
core/transport/path_importance.h): exact on the integrating sphere, in agreement with the
fixed roulette on the daylit room and on an inner room while what it learned changes between
passes, and fewer rays traced for the same error where most paths reach nothing the camera
sees (the inner room's outer room)."""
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


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_learned_roulette_integrating_sphere_is_exact(rho):
    """Every wall sensor reads Phi / (4 pi R^2 (1 - rho)) within 2%, σ below 0.5%, with the
    paths' roulette and splitting learned from the second pass's records on."""
    session, flux = render_sphere(rho, rays_per_pass=1 << 16, passes=8)
    assert session.stats()["emission_state"]["roulette_slots_learned"] > 0
    ref = flux / (4 * math.pi * R ** 2 * (1 - rho))
    assert_sensors_read(session, ref)


@pytest.mark.parametrize("emission", ["uniform", "adaptive"])
def test_learned_roulette_agrees_with_the_fixed_one_on_the_daylit_room(emission):
    """Region and every sensor within 4σ of `uniform` with the fixed roulette."""
    scene = fx.load_scene(str(DAYLIT_ROOM))
    runs = {}
    for learned in (False, True):
        s = fx.Session(scene, emission=emission if learned else "uniform", seed=13,
                       rays_per_pass=1 << 16, learned_roulette=learned)
        s.run(passes=120)
        runs[learned] = s
    assert "roulette_slots_learned" not in runs[False].stats()["emission_state"]
    assert runs[True].stats()["emission_state"]["roulette_slots_learned"] > 0
    assert_sessions_agree(runs[False], runs[True], scene.region, 0.03,
                          ("fixed roulette", f"{emission}, learned roulette"))


def test_learned_roulette_agrees_with_portal_on_the_wide_gap_inner_room():
    """On the wide-gap, black-exterior inner room (test_portal.py's `irwb`), `adaptive` with
    the learned roulette agrees with `portal` with the fixed one on the region and every
    sensor within 4σ."""
    scene = IR.build(exterior_reflectance=0.0, ground=0.0, gap=IR.WIDE_GAP)
    runs = {}
    for label, emission, learned in (("portal", "portal", False), ("learned", "adaptive", True)):
        s = fx.Session(scene, emission=emission, seed=9, rays_per_pass=1 << 17,
                       learned_roulette=learned)
        s.run(passes=48)
        runs[label] = s
    assert_sessions_agree(runs["portal"], runs["learned"], scene.region, 0.05,
                          ("portal", "adaptive, learned roulette"))


def test_learned_roulette_traces_fewer_rays_for_the_same_error_on_the_inner_room():
    """Under `portal`, most of the inner room's paths bounce in the outer room and never find
    the 2 cm gap: the learned roulette ends them and splits those that pass. Its cost per
    emitted ray (rays traced) times the region's variance (the mean over its pixels of the
    estimated variance) is below half of the fixed roulette's, in each of three seeds, at the
    same number of emitted rays. Tests do not time; this is the efficiency in rays.

    Seeds 1-3 measured 0.05-0.08 (0.06-0.09 in session 19), with 1-3% of the region's pixels
    still dark against 88-89% with the fixed roulette (whose dark pixels count as no variance:
    the ratio flatters it).
    In time, session 19 measured the region's RMS at 2.06 fixed and 0.56 learned (20 s,
    seeds 1-3, against the 240 s reference)."""
    scene = fx.load_scene(str(INNER_ROOM))
    no_sensors = fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3)))
    x0, y0, x1, y1 = scene.region
    for seed in (1, 2, 3):
        cost, dark = {}, {}
        for learned in (False, True):
            s = fx.Session(scene, sensors=no_sensors, emission="portal", seed=seed,
                           rays_per_pass=1 << 17, learned_roulette=learned)
            s.run(passes=40)
            lum = s.luminance()[y0:y1, x0:x1]
            err = s.luminance_error()[y0:y1, x0:x1].astype(np.float64)
            cost[learned] = float(np.mean(err ** 2)) * s.stats()["rays_traced"]
            dark[learned] = float(np.mean(lum <= 0))
        print(f"seed {seed}: variance x rays traced, learned / fixed "
              f"{cost[True] / cost[False]:.3f}; dark pixels {dark}")
        assert cost[True] < 0.5 * cost[False], (seed, cost)
        assert dark[True] < 0.25 * dark[False], (seed, dark)

"""The adaptive emission density (Algorithm 2 of METHOD.md): unbiased against `uniform` while its
density is rebuilt between passes, concentrating where light reaches the camera, and within its
memory bound."""
import pathlib

import numpy as np
import pytest

import fenestra as fx

ROOT = pathlib.Path(__file__).resolve().parents[2]
INNER_ROOM = ROOT / "scenes/inner_room/inner_room.fenestra.json"
DAYLIT_ROOM = ROOT / "scenes/daylit_room/daylit_room.fenestra.json"


def region_estimate(session, region):
    """Mean luminance over the region and its standard error (pixels are independent tallies
    of the same rays; their errors add as independent, which test_unbiased checks)."""
    x0, y0, x1, y1 = region
    lum = session.luminance()[y0:y1, x0:x1].astype(np.float64)
    err = session.luminance_error()[y0:y1, x0:x1].astype(np.float64)
    return lum.mean(), np.sqrt((err ** 2).sum()) / err.size


def agree(a, sa, b, sb, sigmas=4.0):
    return abs(a - b) <= sigmas * np.hypot(sa, sb)


def assert_sessions_agree(a, b, region, max_rel_sigma, labels=("a", "b")):
    """a and b agree within 4σ on the region's mean, each with a relative σ below
    max_rel_sigma (so that agreeing means something), and at every sensor."""
    (ma, sa), (mb, sb) = region_estimate(a, region), region_estimate(b, region)
    print(f"region: {labels[0]} {ma:.3f} ± {sa:.3f}, {labels[1]} {mb:.3f} ± {sb:.3f}")
    assert sa < max_rel_sigma * ma and sb < max_rel_sigma * mb, (ma, sa, mb, sb)
    assert agree(ma, sa, mb, sb), (ma, sa, mb, sb)
    ea, sea = a.illuminance(), a.illuminance_error()
    eb, seb = b.illuminance(), b.illuminance_error()
    assert np.all(np.abs(ea - eb) <= 4 * np.hypot(sea, seb)), np.abs(ea - eb) / np.hypot(sea, seb)


def test_adaptive_agrees_with_uniform_on_the_daylit_room():
    """Region and every sensor within 4σ of `uniform`, the density rebuilt after every one of
    the passes, including the sky light reflected by the ground before it enters."""
    scene = fx.load_scene(str(DAYLIT_ROOM))
    runs = {}
    for emission in ("uniform", "adaptive"):
        s = fx.Session(scene, emission=emission, seed=7, rays_per_pass=1 << 16)
        s.run(passes=150)
        runs[emission] = s
    st = runs["adaptive"].stats()
    assert st["passes"] == 150 and st["emission_state"]["learned"] == 1.0
    assert st["emission_state"]["cells"] > 9 * 36 * 16, "the position trees never refined"
    assert_sessions_agree(runs["uniform"], runs["adaptive"], scene.region, 0.02,
                          ("uniform", "adaptive"))


def test_learned_density_concentrates_on_the_inner_room():
    """Issue 4: after learning, the fraction of emitted rays that reach the camera's pixels is
    at least 10x that of `uniform` (camera only: no sensors count)."""
    scene = fx.load_scene(str(INNER_ROOM))
    no_sensors = fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3)))
    fractions = {}
    for emission in ("uniform", "adaptive"):
        s = fx.Session(scene, sensors=no_sensors, emission=emission, seed=3, rays_per_pass=1 << 16)
        s.run(passes=40)
        fractions[emission] = s.stats()["useful_fraction_per_pass"]
    uniform = np.mean(fractions["uniform"])
    learned = np.mean(fractions["adaptive"][-10:])
    print(f"useful fraction: uniform {uniform:.5f}, adaptive after learning {learned:.5f} "
          f"({learned / uniform:.1f}x)")
    assert uniform > 0
    assert learned >= 10 * uniform


def test_memory_bound_at_default_settings():
    """The learned density stays within 64 MB at the default settings, and says so."""
    scene = fx.load_scene(str(INNER_ROOM))
    s = fx.Session(scene, emission="adaptive", seed=1, rays_per_pass=1 << 16)
    s.run(passes=30)
    state = s.stats()["emission_state"]
    assert state["memory_bound_bytes"] == 64 * 2 ** 20
    assert 0 < state["memory_bytes"] <= state["memory_bound_bytes"]
    assert 0 < state["cells_with_data"] <= state["cells"]

"""Renders of the article's house (scenes/house/make_house.py) for issue 4's unbiasedness
tests, test_adaptive_house.py and test_adaptive_snow_house.py (two files, so that the two
pytest workers share them).

Agreement is |a - b| <= 4 hypot(σa, σb), σ from luminance_error() / illuminance_error() (for the
region mean sqrt(Σσ²)/n: pixels are independent tallies, which test_unbiased checks). Each σ is
asserted small enough to make that meaningful: ≤ 3% at every sensor, ≤ 6% on the region mean
(REGION_MAX_REL_SIGMA). The two sides of a comparison use different seeds, so their direct
light (gathered from the receivers, the same for every strategy) is independent too. Pass
counts, not seconds, so the numbers depend only on the seeds and the thread count.
"""
import pathlib
import time

import numpy as np

import fenestra as fx

ROOT = pathlib.Path(__file__).resolve().parents[2]
HOUSE_DIR = ROOT / "scenes" / "house"

RAYS_PER_PASS = 1 << 16
# The region (the bedroom's north wall, out of the sun) is the expensive part, for `uniform`
# above all: its disk covers the 300 m ground, and the region's light arrives on its rare rays
# through the camera room's windows or off the ground near them. Measured with these seeds
# (session 32, passes of 2^16 rays, 2 threads), region σ / sensors' largest σ: house `uniform`
# 9.9% / 2.1% after 3000 passes, 5.1% / 1.1% after 12 000, 3.95% / 0.95% after 20 000 (133 s),
# 3.79% after 22 000; `adaptive` 0.6% / 0.7% after 600 (17 s); tagged `portal+adaptive` 1.0% /
# 1.0% after 150 (11 s); snow `uniform` 3.5% / 0.9% after 6000 (78 s), `adaptive` 0.8% / 0.9%
# after 300 (12 s). The learned strategies' σ is far below the bounds, so their budgets are
# for the rebuilds and the learned state; `uniform`'s set the test's time. The house's ran
# 22 000 passes against a 4% bound until session 35 (~4 min alone, ~9 under CI's load beside
# the other worker, a quarter of CI's time); at 12 000 the region's 4σ band is ±21% instead of
# ±16%, and the sensors (σ ~1.1%, bands ±5%) carry the sharper check.
REGION_MAX_REL_SIGMA = 0.06
SENSOR_MAX_REL_SIGMA = 0.03
PASSES = {
    ("house", "uniform"): 12000,
    ("house", "adaptive"): 600,
    ("house_snow", "uniform"): 6000,
    ("house_snow", "adaptive"): 300,
    ("house_tagged", "portal+adaptive"): 150,
}
SEEDS = {"uniform": 1001, "adaptive": 2002, "portal+adaptive": 3003}
MIN_REBUILDS = 10  # the density is rebuilt after every pass
# The bound guards that the learned density is in use (`uniform` against itself would read 1x);
# better transport for both moves it. On the 300 m ground most of `uniform`'s rays land on the
# ground, and its first bounce there aims at the glass (Session(aim_at_glass=True)), so 3.6% of
# them reach a receiver on the house (10.9% on the snow). Measured (session 32, the budgets
# above, last 10 passes): `adaptive` 20.3% on the house (5.7x), 25.2% on the snow (2.3x),
# tagged `portal+adaptive` 18.7% (5.2x). On the 36 m ground (until session 31) the bounds were
# 5, 2.5 and 5 (`uniform` 0.46%-9.4%).
LEARNED_USEFUL_RATIO = {"house": 3, "house_snow": 2, "house_tagged": 4}


class Render:
    """What one session measured, kept after the session is gone."""

    def __init__(self, scene, stem, emission, seed, passes):
        s = fx.Session(scene, emission=emission, seed=seed, rays_per_pass=RAYS_PER_PASS)
        self.stem, self.emission, self.passes = stem, emission, passes
        self.state_before = dict(s.stats()["emission_state"])
        t = time.perf_counter()
        assert s.run(passes=passes)
        self.seconds = time.perf_counter() - t
        x0, y0, x1, y1 = scene.region
        lum = s.luminance()[y0:y1, x0:x1].astype(np.float64)
        err = s.luminance_error()[y0:y1, x0:x1].astype(np.float64)
        self.region, self.region_sigma = lum.mean(), np.sqrt((err ** 2).sum()) / err.size
        self.E = np.asarray(s.illuminance(), dtype=np.float64)
        self.sE = np.asarray(s.illuminance_error(), dtype=np.float64)
        self.stats = s.stats()
        print(f"\n{stem} {emission}: {passes} passes in {self.seconds:.1f} s "
              f"({self.stats['rays_per_second'] / 1e6:.2f} Mrays/s), region "
              f"{self.region:.1f} ± {self.region_sigma:.1f} cd/m² "
              f"({100 * self.region_sigma / self.region:.1f}%), sensors σ ≤ "
              f"{100 * np.max(self.sE / self.E):.2f}%, useful fraction "
              f"{self.stats['useful_fraction']:.4f}, state {self.stats['emission_state']}")


def render(scene, stem, emission):
    return Render(scene, stem, emission, SEEDS[emission], PASSES[(stem, emission)])


def assert_agrees(ref, run):
    """Region mean and every sensor of `run` within 4σ of `ref`, each σ small enough."""
    sigma = np.hypot(ref.region_sigma, run.region_sigma)
    z_region = (run.region - ref.region) / sigma
    z_sensors = (run.E - ref.E) / np.hypot(ref.sE, run.sE)
    print(f"{run.stem}: region {ref.emission} {ref.region:.1f} ± {ref.region_sigma:.1f}, "
          f"{run.emission} {run.region:.1f} ± {run.region_sigma:.1f} cd/m², z = {z_region:+.2f}")
    for i, (a, sa, b, sb, z) in enumerate(zip(ref.E, ref.sE, run.E, run.sE, z_sensors)):
        print(f"  sensor {i:2d}: {a:9.1f} ± {sa:6.1f}  {b:9.1f} ± {sb:6.1f} lux  z = {z:+.2f}")

    assert ref.region > 0 and run.region > 0 and np.all(ref.E > 0) and np.all(run.E > 0)
    problems = []  # all of them at once: a σ too large and a disagreement tell apart
    for r in (ref, run):
        if r.region_sigma > REGION_MAX_REL_SIGMA * r.region:
            problems.append(f"{r.emission}: region σ {r.region_sigma:.2f} of {r.region:.2f} "
                            f"cd/m² ({100 * r.region_sigma / r.region:.1f}%) after {r.passes} "
                            f"passes, more than {100 * REGION_MAX_REL_SIGMA:.0f}%")
        big = np.flatnonzero(r.sE > SENSOR_MAX_REL_SIGMA * r.E)
        if big.size:
            problems.append(f"{r.emission}: sensors {big.tolist()} have σ/E "
                            f"{np.round(100 * r.sE[big] / r.E[big], 2).tolist()}% after "
                            f"{r.passes} passes, more than {100 * SENSOR_MAX_REL_SIGMA:.0f}%")
    if abs(z_region) > 4:
        problems.append(f"region: {ref.emission} {ref.region:.2f} ± {ref.region_sigma:.2f}, "
                        f"{run.emission} {run.region:.2f} ± {run.region_sigma:.2f} cd/m², "
                        f"z = {z_region:+.2f}")
    bad = np.flatnonzero(np.abs(z_sensors) > 4)
    if bad.size:
        problems.append(
            f"sensors beyond 4σ: {bad.tolist()}, z = {np.round(z_sensors[bad], 2).tolist()}, "
            f"{ref.emission} {np.round(ref.E[bad], 1).tolist()} ± "
            f"{np.round(ref.sE[bad], 1).tolist()}, {run.emission} "
            f"{np.round(run.E[bad], 1).tolist()} ± {np.round(run.sE[bad], 1).tolist()} lux")
    assert not problems, "\n".join(problems)


def assert_learned_and_rebuilt(run, uniform):
    """The run rebuilt its density after each of at least MIN_REBUILDS passes, refined it
    (more cells than at the start), within its memory bound, and the learned density is in use:
    emitted rays reach the camera or a sensor at least LEARNED_USEFUL_RATIO times as often as
    with `uniform` (else the agreement would be `uniform` against itself)."""
    st, before, state = run.stats, run.state_before, run.stats["emission_state"]
    assert st["emission"] == run.emission
    assert st["passes"] == run.passes >= MIN_REBUILDS
    assert before["learned"] == 0.0 and state["learned"] == 1.0
    assert state["cells"] > before["cells"], ("the learned density never refined", before, state)
    assert 0 < state["cells_with_data"] <= state["cells"]
    assert 0 < state["memory_bytes"] <= state["memory_bound_bytes"]
    learned = np.mean(st["useful_fraction_per_pass"][-10:])
    ratio = LEARNED_USEFUL_RATIO[run.stem]
    assert learned >= ratio * uniform.stats["useful_fraction"], (learned, uniform.stats)


def load_scene(stem):
    return fx.load_scene(str(HOUSE_DIR / f"{stem}.fenestra.json"))

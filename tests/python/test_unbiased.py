"""Unbiasedness and the error estimate, on a small daylit room with a glazed window, several
bounces, a CIE clear sky and a sun patch on the floor.

Issue wording: "two different seeds give means that agree within 4 sigma of the estimated
error; the estimated sigma itself is checked against the spread over 8 seeds". Also: the same
seed and thread count give bit-identical results, and different thread counts agree within
4 sigma.

The eight seeded sessions are run once per module (about 3 M forward rays each); every test
reads them.
"""
import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

W, D, H = 3.0, 3.0, 2.5                # room: x east, y north, z up; south wall at y = 0
WINDOW = (0.75, 0.9, 2.25, 2.1)        # (x0, z0, x1, z1) in the south wall
RAYS_PER_PASS = 1 << 16
PASSES = 48                            # also 48 direct-light samples per pixel and sensor
SEEDS = range(1, 9)
THREADS = 2

# Two-sided 99.9% bounds of sqrt(chi2_k / k) (scipy.stats.chi2.ppf([5e-4, 1 - 5e-4], k) / k):
# the ratio of a sample standard deviation over 8 seeds (k = 7) to the true sigma, and of the
# pooled ratio over 4 sensors (k = 28, if they were independent).
CHI7_999 = (np.sqrt(0.06927), np.sqrt(3.7168))     # (0.263, 1.928)
CHI28_999 = (np.sqrt(0.34487), np.sqrt(2.1179))    # (0.587, 1.455)


def room_scene():
    """3 x 3 x 2.5 m room, one 1.5 x 1.2 m pane of 6 mm clear glass facing south, walls of
    reflectance 0.5 to 0.7, a darker ground outside, CIE type 12 sky and a sun at 40 degrees
    whose patch falls on the floor through the window."""
    s = fx.Scene()
    x0, z0, x1, z1 = WINDOW
    s.add_mesh(*geometry.rectangle((0, 0, 0), (W, 0, 0), (0, D, 0)),
               material=fx.Diffuse(0.5), name="floor")
    s.add_mesh(*geometry.rectangle((0, 0, H), (W, 0, 0), (0, D, 0)),
               material=fx.Diffuse(0.7), name="ceiling")
    s.add_mesh(*geometry.rectangle((0, 0, 0), (W, 0, 0), (0, 0, H), holes=[(x0, z0, x1, z1)]),
               material=fx.Diffuse(0.6), name="south wall")
    s.add_mesh(*geometry.merge(geometry.rectangle((0, D, 0), (W, 0, 0), (0, 0, H)),
                               geometry.rectangle((0, 0, 0), (0, D, 0), (0, 0, H)),
                               geometry.rectangle((W, 0, 0), (0, D, 0), (0, 0, H))),
               material=fx.Diffuse((0.6, 0.55, 0.5)), name="walls")
    s.add_mesh(*geometry.rectangle((x0, 0, z0), (x1 - x0, 0, 0), (0, 0, z1 - z0)),
               material=fx.Glass(1.52, 0.96), portal=np.ones(2, dtype=np.int64), name="window")
    s.add_mesh(*geometry.rectangle((-2, -4, 0), (7, 0, 0), (0, 9, 0), holes=[(2, 4, 5, 7)]),
               material=fx.Diffuse(0.2), name="ground")
    s.sky = fx.Sky.cie(12, 40, 200, horizontal_illuminance=10000)
    s.sun = fx.Sun(40, 200, 60000)
    return s


CAMERA = fx.Camera((1.5, 2.8, 1.4), (1.5, 0.0, 1.1), fov=75, width=16, height=12)
SENSORS = fx.Sensors(
    np.array([[0.75, 1.0, 0.85], [1.5, 1.5, 0.85], [2.25, 2.5, 0.85], [2.99, 1.5, 1.2]]),
    np.array([[0, 0, 1], [0, 0, 1], [0, 0, 1], [-1, 0, 0]], dtype=float))


def render(seed, threads=THREADS):
    session = fx.Session(room_scene(), camera=CAMERA, sensors=SENSORS, seed=seed,
                         threads=threads, rays_per_pass=RAYS_PER_PASS)
    assert session.run(passes=PASSES)
    return {
        "L": session.luminance(), "dL": session.luminance_error(),
        "E": session.illuminance(), "dE": session.illuminance_error(),
        "stats": session.stats(),
    }


@pytest.fixture(scope="module")
def runs():
    """Seeds 1..8, two threads each."""
    return {seed: render(seed) for seed in SEEDS}


def image_mean(run):
    """Mean luminance over the image and its estimated error, sqrt(sum sigma_p^2) / N. That
    treats pixels as independent; one forward ray reaches several pixels, so the true error is
    somewhat larger (positive correlation)."""
    L, dL = run["L"].astype(np.float64), run["dL"].astype(np.float64)
    return L.mean(), np.sqrt((dL ** 2).sum()) / L.size


def assert_agree(a, b):
    """Image means and every sensor within 4 combined sigma, every pixel within 4.5 (many
    pixels); returns the pixel z-scores where either run has an error."""
    (ma, sa), (mb, sb) = image_mean(a), image_mean(b)
    assert abs(ma - mb) < 4 * np.hypot(sa, sb), (ma, mb, sa, sb)
    z_e = (a["E"] - b["E"]) / np.hypot(a["dE"], b["dE"])
    assert (np.abs(z_e) < 4).all(), z_e
    s = np.hypot(a["dL"].astype(float), b["dL"].astype(float))
    mask = s > 0
    z = (a["L"][mask].astype(float) - b["L"][mask]) / s[mask]
    assert np.abs(z).max() < 4.5, np.abs(z).max()
    return z


def test_scene_is_what_it_claims(runs):
    """Sanity: glass, sun and sky all matter, the room is lit, errors are a few percent."""
    r = runs[1]
    assert r["stats"]["rays_emitted"] == PASSES * RAYS_PER_PASS
    assert r["stats"]["threads"] == THREADS
    L, dL = r["L"], r["dL"]
    assert np.isfinite(L).all() and np.isfinite(dL).all() and (L >= 0).all()
    lit = L > 0
    assert lit.mean() > 0.9                      # only the view below the horizon is black
    assert L.max() > 10 * np.median(L)          # the window (sky through glass) stands out
    assert np.median(dL[lit] / L[lit]) < 0.15
    assert (r["E"] > 500).all() and (r["dE"] / r["E"] < 0.02).all()


def test_two_seeds_agree_within_4_sigma(runs):
    """Seeds 1 and 2: image mean and each sensor agree within 4 combined sigma, and the
    per-pixel z-scores look standard normal (none beyond 4.5, mean z^2 near 1)."""
    a, b = runs[1], runs[2]
    z = assert_agree(a, b)
    assert z.size > 150
    # mean z^2 over ~190 pixels: chi2 with ~190 dof / 190 is 1 +- 0.1 (less if correlated).
    assert 0.6 < np.mean(z ** 2) < 1.5, np.mean(z ** 2)
    # And the two seeds really are different random streams.
    assert not np.array_equal(a["L"], b["L"])


def test_error_estimate_matches_spread_over_8_seeds_per_pixel(runs):
    """For each pixel: sample variance of the luminance over 8 seeds against the mean
    estimated variance. For an honest estimate each ratio is distributed as chi2_7 / 7; pooled
    over ~190 pixels (positively correlated, so fewer effective ones) sqrt of the mean ratio
    stays well inside 0.75..1.3."""
    L = np.array([runs[s]["L"] for s in SEEDS], dtype=np.float64)
    dL = np.array([runs[s]["dL"] for s in SEEDS], dtype=np.float64)
    est_var = (dL ** 2).mean(axis=0)
    spread_var = L.var(axis=0, ddof=1)
    mask = (dL > 0).all(axis=0)
    assert mask.sum() > 150
    ratio = np.sqrt((spread_var[mask] / est_var[mask]).mean())
    assert 0.75 < ratio < 1.3, ratio
    # Same, weighting by variance (dominated by the brightest pixels, the window).
    ratio_w = np.sqrt(spread_var[mask].sum() / est_var[mask].sum())
    assert 0.75 < ratio_w < 1.3, ratio_w
    # No single pixel far outside the chi2_7 99.9% band by more than a factor 1.5.
    single = np.sqrt(spread_var[mask] / est_var[mask])
    assert single.max() < 1.5 * CHI7_999[1], single.max()


def test_error_estimate_matches_spread_over_8_seeds_image_mean(runs):
    """The image mean over 8 seeds: its sample standard deviation against the mean estimated
    sigma (pixels taken as independent). One chi2_7 draw: the ratio lies in the 99.9% band
    0.26..1.93; pixel correlation can only push it up."""
    means = np.array([image_mean(runs[s])[0] for s in SEEDS])
    sigmas = np.array([image_mean(runs[s])[1] for s in SEEDS])
    ratio = means.std(ddof=1) / np.sqrt((sigmas ** 2).mean())
    assert CHI7_999[0] < ratio < CHI7_999[1], (ratio, means, sigmas)


def test_error_estimate_matches_spread_over_8_seeds_sensors(runs):
    """Each sensor's illuminance over 8 seeds: sample sigma against estimated sigma, each in the
    chi2_7 99.9% band, pooled over the 4 sensors in the chi2_28 band."""
    E = np.array([runs[s]["E"] for s in SEEDS])
    dE = np.array([runs[s]["dE"] for s in SEEDS])
    ratio = E.var(axis=0, ddof=1) / (dE ** 2).mean(axis=0)
    assert (np.sqrt(ratio) > CHI7_999[0]).all() and (np.sqrt(ratio) < CHI7_999[1]).all(), ratio
    pooled = np.sqrt(ratio.mean())
    assert CHI28_999[0] < pooled < CHI28_999[1], pooled


def test_same_seed_and_threads_is_bit_identical(runs):
    """Rerunning seed 1 on 2 threads reproduces luminance() and illuminance() bit for bit."""
    again = render(1)
    first = runs[1]
    assert again["L"].dtype == first["L"].dtype
    assert again["L"].tobytes() == first["L"].tobytes()
    assert again["E"].tobytes() == first["E"].tobytes()
    assert again["dL"].tobytes() == first["dL"].tobytes()
    assert again["dE"].tobytes() == first["dE"].tobytes()


def test_thread_counts_agree_within_4_sigma(runs):
    """threads=1 uses other random streams than threads=2, but the same estimator: image
    mean, every sensor, and the pixels agree within 4 combined sigma."""
    one, two = render(1, threads=1), runs[1]
    assert one["stats"]["threads"] == 1
    assert_agree(one, two)

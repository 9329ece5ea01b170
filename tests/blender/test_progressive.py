"""The header's statistics (progressive.py, no Blender needed): the noise figure and the
line's format."""
import re

import numpy as np
import pytest

from fenestra.progressive import format_stats, relative_noise


def test_relative_noise_ignores_fireflies():
    """A clean image (1% error per pixel) with a firefly and a sun disc: still 1%. The RMS error
    over the mean luminance, the figure this replaced, reads 55% here."""
    rng = np.random.default_rng(3)
    lum = rng.uniform(50.0, 150.0, (120, 160))
    err = 0.01 * lum
    lum[10, 20], err[10, 20] = 2e6, 2e6  # a firefly: one ray with a huge weight
    lum[60:63, 80:83], err[60:63, 80:83] = 1e8, 1e6  # the sun disc, well converged
    assert relative_noise(lum, err) == pytest.approx(0.01)
    assert np.sqrt((err ** 2).mean()) / lum.mean() > 0.5  # the firefly's
    # unlit pixels have no estimate; a black image has none at all
    lum[:, :100] = err[:, :100] = 0.0
    assert relative_noise(lum, err) == pytest.approx(0.01)
    assert np.isnan(relative_noise(np.zeros((4, 4)), np.zeros((4, 4))))


def test_relative_noise_falls_as_one_over_sqrt_rays():
    """A pixel reached by n rays of similar weight: about 1/sqrt(n)."""
    rng = np.random.default_rng(4)
    for n in (4, 100):
        hits = rng.exponential(1.0, (2000, n))  # per pixel, n contributions
        lum = hits.mean(axis=1)
        err = hits.std(axis=1, ddof=1) / np.sqrt(n)
        assert abs(relative_noise(lum, err) * np.sqrt(n) - 1.0) < 0.25


def test_noise_is_printed_with_fixed_decimals():
    stats = {"passes": 7, "rays_per_second": 2.5e6, "useful_fraction": 0.01}
    assert "noise 220.0%" in format_stats(stats, 2.2)
    assert "noise 0.4%" in format_stats(stats, 0.0043)
    assert "noise n/a" in format_stats(stats, float("nan"))
    assert "e+" not in format_stats(stats, 2.2) and "e-" not in format_stats(stats, 0.0043)


# The header line, for the tests that read it (also the final render's and the GUI test's).
HEADER = re.compile(r"Pass (\d+) \| ([\d.]+) M rays/s \| noise (n/a|\d+\.\d%) \| "
                    r"useful ([\d.e+-]+) \(overall ([\d.e+-]+)\)")


def test_useful_fraction_is_the_latest_pass():
    stats = {"passes": 3, "rays_per_second": 1.4e6, "useful_fraction": 0.000228,
             "useful_fraction_per_pass": [0.000244, 0.000244, 0.000195]}
    line = format_stats(stats, 0.5)
    assert line == "Pass 3 | 1.40 M rays/s | noise 50.0% | useful 0.000195 (overall 0.000228)"
    match = HEADER.fullmatch(line)
    assert match and float(match[4]) == 0.000195 and float(match[5]) == 0.000228
    # no pass yet: the cumulative value stands in
    assert format_stats({"useful_fraction": 0.0}, float("nan")).endswith("useful 0 (overall 0)")

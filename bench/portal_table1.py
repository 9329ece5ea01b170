"""The article's Table 1 on the inner room: equal wall-clock time per strategy, mean and RMS
error of the luminance over the measurement region against a long reference render
(bench/equal_time.py), the variance ratio against `uniform`, and the useful fraction.
Writes docs/PERFORMANCE.md.

Targets (issue 3): `portal` (window + door) at least 3x lower RMS than `uniform`, i.e. at
least 9x less time to the same noise; the article had 2.6x.
"""
from __future__ import annotations

import argparse

from equal_time import Strategy, compare, reference, table
from perf_doc import ROOT, update_section

SCENE = str(ROOT / "scenes/inner_room/inner_room.fenestra.json")
GAP = str(ROOT / "scenes/inner_room/inner_room_gap.fenestra.json")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seconds", type=float, default=60.0, help="time per strategy and seed")
    p.add_argument("--reference-seconds", type=float, default=600.0)
    args = p.parse_args()
    # The reference is unbiased for any marking: portal with defensive mixing, window + door.
    ref = reference(Strategy("portal", SCENE, "portal", 0.1), args.reference_seconds,
                    ROOT / "bench/results", camera_only=True)
    strategies = [
        Strategy("uniform", SCENE, "uniform"),
        Strategy("portal, window + door (α = 0.1)", SCENE, "portal", 0.1),
        Strategy("portal, window + door (α = 0)", SCENE, "portal", 0.0),
        Strategy("portal, gap only (α = 0)", GAP, "portal", 0.0),
        Strategy("portal, gap only (α = 0.1)", GAP, "portal", 0.1),
    ]
    # Camera only, as the learned-density benchmark: the useful fraction is then the share
    # of rays that reach the image.
    results = compare(strategies, ref, args.seconds, camera_only=True)
    update_section("portal_table1", "\n".join([
        "## Portal emission on the inner room (the article's Table 1)",
        "",
        f"Equal time: {args.seconds:g} s per strategy and seed on all cores, camera only; RMS of",
        "the per-pixel error over the scene's region, averaged over two seeds (each seed's",
        "own RMS beside it), against a "
        f"{args.reference_seconds:g} s reference",
        "(portal, window + door, α = 0.1, unbiased for any marking) whose own variance is",
        "removed. α = 0 is the article's pure method: it misses light that reaches the openings",
        "after a bounce outside (ground ρ = 0.2 here), and with only the gap marked the light",
        "that reaches the gap after a bounce in the outer room. The article: uniform RMS 30.3,",
        "portal 11.7 (2.6x lower), gap 5.7x too dark. Target: portal >= 3x lower RMS than uniform.",
        "",
        table(results, ref, f"portal α = 0.1, {args.reference_seconds:g} s"),
    ]))


if __name__ == "__main__":
    main()

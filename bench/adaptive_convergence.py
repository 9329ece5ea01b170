"""Issue 4: equal-time comparison of `uniform`, `portal`, `adaptive` and `portal+adaptive`
on the inner room and the house (and its snow variant), against a long reference render
(bench/equal_time.py); RMS over time, one PNG per scene; and how long the learned density
takes to learn (the time until the useful fraction per pass reaches 90% of its final value).
Sessions run with the camera only (no sensors), so the learned density serves the image that
is measured.

Targets: inner room adaptive >= 3x and portal+adaptive >= 5x lower RMS than uniform; house
adaptive >= 6x (the article: 1.66x and 4.25x).
"""
from __future__ import annotations

import argparse

import numpy as np

from equal_time import SEEDS, Result, Strategy, compare, fx, reference, table
from perf_doc import ROOT, update_section

RESULTS = ROOT / "bench" / "results"
# Scene file, strategies, and the reference's strategy: one unbiased for any marking and not
# among the learned ones where it can be helped, so a heavy tail they share with it (light
# their learned part has not found yet) does not flatter them. On the houses `portal+adaptive`
# is by far the least noisy (`adaptive`'s 240 s reference had a per-pixel σ of 403 cd/m² in
# session 26, its heavy tail), so it makes the reference there.
SCENES = {
    "inner_room": ("scenes/inner_room/inner_room.fenestra.json",
                   ["uniform", "portal", "adaptive", "portal+adaptive"], "portal"),
    "house": ("scenes/house/house_tagged.fenestra.json",
              ["uniform", "adaptive", "portal+adaptive"], "portal+adaptive"),
    "house_snow": ("scenes/house/house_snow.fenestra.json",
                   ["uniform", "adaptive", "portal+adaptive"], "portal+adaptive"),
}
# Without aiming bounces outside at the glass (Session(aim_at_glass=False)).
UNAIMED = {"house": ["uniform", "adaptive"]}
# What a scene's table should say of its file.
NOTES = {"house_snow": "The snow file tags no face: its `portal+adaptive` rows emit through the "
                       "glass panes, which stand in for the portals."}
# The same scene with no face tagged, where the glass panes stand in for the portals (on the
# inner room the window's pane alone: its doorway and the gap are unglazed).
UNTAGGED = {"inner_room": "bench/results/inner_room_untagged.fenestra.json",
            "house": "scenes/house/house.fenestra.json"}


def inner_room_untagged() -> None:
    import sys
    sys.path.insert(0, str(ROOT / "scenes" / "inner_room"))
    import make_inner_room
    RESULTS.mkdir(parents=True, exist_ok=True)
    make_inner_room.build(tagged=False).save(str(ROOT / UNTAGGED["inner_room"]))


def learn_seconds(file: str, emission: str, seconds: float) -> float:
    """When the useful fraction per pass first reaches 90% of its final value (the mean of
    the last 10% of passes), at the run's average pass rate."""
    s = fx.Session(fx.load_scene(str(ROOT / file)), sensors=fx.Sensors(np.zeros((0, 3)),
                   np.zeros((0, 3))), emission=emission, seed=7)
    s.run(seconds=seconds)
    st = s.stats()
    useful = np.asarray(st["useful_fraction_per_pass"])
    final = useful[-max(1, len(useful) // 10):].mean() if len(useful) else 0.0
    first = int(np.argmax(useful >= 0.9 * final)) if final > 0 else 0
    return st["seconds"] * (first + 1) / max(1, len(useful))


def plot(name: str, runs: list[Result]) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4))
    for r in runs:
        t, rms = zip(*r.curve)
        ax.loglog(t, np.maximum(rms, 1e-9), label=r.strategy.label)
    ax.set_xlabel("seconds (2 cores)")
    ax.set_ylabel("RMS error over the region, cd/m²")
    ax.set_title(name)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1))  # off the curves
    out = ROOT / "docs" / f"convergence_{name}.png"
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    return out.name


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--step", type=float, default=5.0)
    p.add_argument("--reference-seconds", type=float, default=600.0)
    p.add_argument("--scenes", nargs="*", default=list(SCENES))
    p.add_argument("--seeds", type=int, default=SEEDS, help="runs per strategy (heavy tails)")
    args = p.parse_args()
    for name in args.scenes:
        file, strategies, ref_emission = SCENES[name]
        if name == "inner_room":
            inner_room_untagged()
        path = str(ROOT / file)
        ref = reference(Strategy(ref_emission, path, ref_emission), args.reference_seconds,
                        RESULTS, camera_only=True)
        # Each learned strategy also with guided bounces (core/transport/bounce_guide.h), and
        # `uniform` too: the guided rows' baseline with the same bounces.
        rows = [Strategy(e, path, e) for e in strategies]
        rows += [Strategy(f"{e} + guiding", path, e, guiding=True) for e in strategies
                 if e == "uniform" or "adaptive" in e]
        rows += [Strategy(f"{e}, cosine bounces outside", path, e, aim_at_glass=False)
                 for e in UNAIMED.get(name, [])]
        if name in UNTAGGED:
            rows.append(Strategy("portal+adaptive, untagged (the glass as portals)",
                                 str(ROOT / UNTAGGED[name]), "portal+adaptive"))
        # The article's baseline: no optimization, paths ended by the fixed roulette.
        rows.append(Strategy("uniform, fixed roulette", path, "uniform", learned_roulette=False))
        runs = compare(rows, ref, args.seconds, args.step, camera_only=True, seeds=args.seeds)
        learn = {e: f"{learn_seconds(file, e, args.seconds):.1f} s" for e in strategies
                 if "adaptive" in e}
        png = plot(name, runs)
        update_section(f"adaptive_{name}", "\n".join([
            f"## Learned emission density on `{name}`",
            "",
            f"Equal time: {args.seconds:g} s per strategy and seed, camera only; RMS of the",
            "per-pixel error over the scene's region against the reference, averaged over",
            f"{args.seeds} seeds, with the reference's own variance (from its two halves)",
            "removed. The time to learn is when the useful fraction per pass first reaches 90%",
            "of its final value." + (f" {NOTES[name]}" if name in NOTES else ""),
            "",
            table(runs, ref, f"{ref_emission}, {args.reference_seconds:g} s", learn,
                  "time to learn"),
            "",
            f"![RMS over time]({png})",
        ]))


if __name__ == "__main__":
    main()

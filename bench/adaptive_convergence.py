"""Issue 4: equal-time comparison of `uniform`, `portal`, `adaptive` and `portal+adaptive`
on the inner room and the house (and its snow variant), against a long reference render;
RMS over time, one PNG per scene; and how long the learned density takes to learn (the
time until the useful fraction per pass reaches 90% of its final value). Sessions run with
the camera only (no sensors), so the learned density serves the image that is measured.

Targets: inner room adaptive >= 3x and portal+adaptive >= 5x lower RMS than uniform; house
adaptive >= 6x (the article: 1.66x and 4.25x).
"""
from __future__ import annotations

import argparse
import pathlib

import numpy as np

from equal_time import fx
from perf_doc import ROOT, update_section

RESULTS = ROOT / "bench" / "results"
NO_SENSORS = fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3)))
SCENES = {
    "inner_room": ("scenes/inner_room/inner_room.fenestra.json",
                   ["uniform", "portal", "adaptive", "portal+adaptive"]),
    "house": ("scenes/house/house_tagged.fenestra.json",
              ["uniform", "adaptive", "portal+adaptive"]),
    "house_snow": ("scenes/house/house_snow.fenestra.json", ["uniform", "adaptive"]),
}


def region(session, scene) -> np.ndarray:
    x0, y0, x1, y1 = scene.region
    return session.luminance()[y0:y1, x0:x1].astype(np.float64)


def reference(name: str, file: str, emission: str, seconds: float) -> np.ndarray:
    cache = RESULTS / f"{name}_{emission.replace('+', '_')}_{seconds:g}s.npy"
    if cache.exists():
        return np.load(cache)
    scene = fx.load_scene(str(ROOT / file))
    s = fx.Session(scene, sensors=NO_SENSORS, emission=emission, seed=999)
    s.run(seconds=seconds)
    RESULTS.mkdir(parents=True, exist_ok=True)
    np.save(cache, region(s, scene))
    return np.load(cache)


def converge(file: str, emission: str, seconds: float, step: float, ref: np.ndarray) -> dict:
    scene = fx.load_scene(str(ROOT / file))
    s = fx.Session(scene, sensors=NO_SENSORS, emission=emission, seed=1)
    times, rms = [], []
    while s.stats()["seconds"] < seconds:
        s.run(seconds=step)
        image = region(s, scene)
        times.append(s.stats()["seconds"])
        rms.append(float(np.sqrt(np.mean((image - ref) ** 2))))
    st = s.stats()
    useful = np.asarray(st["useful_fraction_per_pass"])
    # Time to learn: first pass whose useful fraction reaches 90% of the final one (mean of
    # the last 10% of passes), converted to seconds at the run's average pass rate.
    final = useful[-max(1, len(useful) // 10):].mean() if len(useful) else 0.0
    first = int(np.argmax(useful >= 0.9 * final)) if final > 0 else 0
    learn_seconds = st["seconds"] * (first + 1) / max(1, len(useful))
    return {"emission": emission, "mean": float(region(s, scene).mean()), "rms": rms[-1],
            "times": times, "rms_curve": rms, "rays": st["rays_emitted"],
            "useful": st["useful_fraction"], "learn_seconds": learn_seconds}


def plot(name: str, runs: list[dict]) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in runs:
        ax.loglog(r["times"], r["rms_curve"], label=r["emission"])
    ax.set_xlabel("seconds (2 cores)")
    ax.set_ylabel("RMS error over the region, cd/m²")
    ax.set_title(name)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    out = ROOT / "docs" / f"convergence_{name}.png"
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    return out.name


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--step", type=float, default=5.0)
    p.add_argument("--reference-seconds", type=float, default=600.0)
    p.add_argument("--reference-emission", default="adaptive")
    p.add_argument("--scenes", nargs="*", default=list(SCENES))
    args = p.parse_args()
    for name in args.scenes:
        file, strategies = SCENES[name]
        ref = reference(name, file, args.reference_emission, args.reference_seconds)
        runs = [converge(file, e, args.seconds, args.step, ref) for e in strategies]
        for r in runs:
            print(f"{name:12s} {r['emission']:16s} mean {r['mean']:9.3f} RMS {r['rms']:9.4g} "
                  f"useful {r['useful']:.4f} learn {r['learn_seconds']:.1f} s", flush=True)
        base = runs[0]["rms"]
        rows = ["| emission | mean cd/m² | RMS cd/m² | RMS ratio vs uniform | variance ratio | rays | "
                "useful fraction | time to learn |", "|---|---|---|---|---|---|---|---|",
                f"| reference ({args.reference_emission}, {args.reference_seconds:g} s) | {ref.mean():.3f} "
                "| | | | | | |"]
        for r in runs:
            ratio = base / r["rms"] if r["rms"] > 0 else float("inf")
            learn = f"{r['learn_seconds']:.1f} s" if "adaptive" in r["emission"] else ""
            rows.append(f"| {r['emission']} | {r['mean']:.3f} | {r['rms']:.4g} | {ratio:.2f}× | "
                        f"{ratio ** 2:.1f}× | {r['rays']:,} | {r['useful']:.4f} | {learn} |")
        png = plot(name, runs)
        update_section(f"adaptive_{name}", "\n".join([
            f"## Learned emission density on `{name}`",
            "",
            f"Equal time: {args.seconds:g} s per strategy, camera only; RMS of the per-pixel",
            "error over the scene's region against the reference. The time to learn is when the",
            "useful fraction per pass first reaches 90% of its final value.",
            "",
            *rows,
            "",
            f"![RMS over time]({png})",
        ]))


if __name__ == "__main__":
    main()

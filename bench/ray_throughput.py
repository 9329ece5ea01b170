"""Engine forward-ray throughput against raw Embree on the rays the engine traced.

Runs build/bench/bench_ray_throughput on each scene twice: as a session of --passes passes
that gathers direct light in each (the direct stage's camera rays are traced as packets, which
raw Embree replays one by one), and with direct light in the first pass only, which leaves the
forward rays alone (a render's passes after the 64th). Writes the ratios to
docs/PERFORMANCE.md. Target (issue 2): the engine's rays per second >= 60% of raw Embree's.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import subprocess
import sys

from perf_doc import ROOT, update_section

SCENES = ["scenes/daylit_room/daylit_room.fenestra.json"]
RESULTS = ROOT / "bench" / "results"


def furnished_room() -> str:
    """The daylit room with 10 dense icospheres standing in for furniture (~205k triangles),
    closer to the triangle counts of real models; written to bench/results (too big to commit)."""
    sys.path.insert(0, str(ROOT / "scenes" / "daylit_room"))
    sys.path.insert(0, str(ROOT / "python_addon"))
    import fenestra as fx
    from fenestra.geometry import icosphere
    from make_daylit_room import build

    scene = build()
    for i in range(10):
        x, y = 0.8 + 0.85 * (i % 5), 1.2 + 1.6 * (i // 5)
        scene.add_mesh(*icosphere((x, y, 0.4), 0.35, 5), material=fx.Diffuse(0.5), name=f"blob{i}")
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / "furnished_room.fenestra.json"
    scene.save(str(path))
    return str(path.relative_to(ROOT))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--passes", type=int, default=40)
    p.add_argument("--scenes", nargs="*", default=None)
    args = p.parse_args()
    scenes = args.scenes or [*SCENES, furnished_room()]
    binary = ROOT / "build" / "bench" / "bench_ray_throughput"
    rows = []
    rays_per_pass = 1 << 17  # the binary's default
    runs = [(scene, direct_passes) for scene in scenes for direct_passes in (args.passes, 1)]
    for scene, direct_passes in runs:
        out = subprocess.run([str(binary), str(ROOT / scene), str(args.threads), str(args.passes),
                              str(rays_per_pass), str(direct_passes)],
                             check=True, capture_output=True, text=True).stdout
        r = json.loads(out)
        direct = "every pass" if direct_passes == args.passes else "first pass only"
        rows.append(f"| `{scene}` | {direct} | {r['threads']} | {r['rays_emitted']:,} | {r['rays_traced']:,} "
                    f"| {r['engine_rays_per_second'] / 1e6:.2f} M/s | {r['raw_rays_per_second'] / 1e6:.2f} M/s "
                    f"| **{r['ratio']:.0%}** | {statistics.median(r['pair_ratios']):.0%} "
                    f"| {min(r['pair_ratios']):.0%}–{max(r['pair_ratios']):.0%} |")
        print(out.strip())
    update_section("ray_throughput", "\n".join([
        "## Forward-ray throughput against raw Embree",
        "",
        f"Every ray a session of {args.passes} passes traced (forward segments, shadow rays to camera",
        "and sensors, camera and sensor rays for direct light) is recorded, then replayed alone",
        "through `rtcIntersect1` / `rtcOccluded1` on a task arena of the same size, with the",
        "engine's ray masks (its occlusion queries look past the glass; walking the panes after",
        "one is the engine's own time). Each figure is the best of 9 runs; engine and raw runs",
        "alternate, so both meet the same load from other work on the machine. Target: the",
        "engine at least 60% of raw Embree.",
        "Each scene runs twice. With direct light in every pass (a session's first 64 passes),",
        "about 30% of the rays are the direct stage's camera rays, which the engine traces as",
        "coherent packets of 16 and the replay one by one. With direct light in the first pass",
        "only (a render's later passes), the forward rays are left alone: that is the forward",
        "rays' own throughput. Their first segments, and a vertex's shadow rays to the sensors",
        "(since session 23), are packets of up to 16 in the engine too. The daylit",
        "room has 44 triangles, so Embree's traversal is nearly free and the engine's per-ray",
        "sampling and connection work dominate; the furnished room (~205k triangles) is closer",
        "to a real model. The last two columns are the median and the range of the ratio within",
        "single engine-raw pairs: how much the machine's load moved it during the run. Between",
        "the machine's spells the same code moves more: forward rays alone on the daylit room",
        "read from 42% to 59% (sessions 14-18), and with direct light in every pass from 49%",
        "to 75%. Since session 19 the learned roulette's bookkeeping (a slot looked up and a",
        "record kept at every diffuse vertex) is part of the engine's time.",
        "",
        "| scene | direct light | threads | rays emitted | rays traced | engine | raw Embree "
        "| engine / raw | median pair | pairs |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *rows,
    ]))


if __name__ == "__main__":
    main()

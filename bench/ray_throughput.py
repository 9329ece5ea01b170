"""Engine forward-ray throughput against raw Embree on the rays the engine traced.

Runs build/bench/bench_ray_throughput on each scene and writes the ratio to
docs/PERFORMANCE.md. Target (issue 2): the engine's rays per second >= 60% of raw Embree's.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import subprocess

from perf_doc import ROOT, update_section

SCENES = ["scenes/daylit_room/daylit_room.fenestra.json"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--passes", type=int, default=40)
    p.add_argument("--scenes", nargs="*", default=SCENES)
    args = p.parse_args()
    binary = ROOT / "build" / "bench" / "bench_ray_throughput"
    rows = []
    for scene in args.scenes:
        out = subprocess.run([str(binary), str(ROOT / scene), str(args.threads), str(args.passes)],
                             check=True, capture_output=True, text=True).stdout
        r = json.loads(out)
        rows.append(f"| `{scene}` | {r['threads']} | {r['rays_emitted']:,} | {r['rays_traced']:,} "
                    f"| {r['engine_rays_per_second'] / 1e6:.2f} M/s | {r['raw_rays_per_second'] / 1e6:.2f} M/s "
                    f"| **{r['ratio']:.0%}** |")
        print(out.strip())
    update_section("ray_throughput", "\n".join([
        "## Forward-ray throughput against raw Embree",
        "",
        "Every ray a session traced in its passes (forward segments, shadow rays to camera and",
        "sensors, camera and sensor rays for direct light) is recorded, then replayed alone",
        "through `rtcIntersect1` / `rtcOccluded1` on a task arena of the same size. Each figure",
        "is the best of 5 runs. Target: the engine at least 60% of raw Embree.",
        "",
        "| scene | threads | rays emitted | rays traced | engine | raw Embree | engine / raw |",
        "|---|---|---|---|---|---|---|",
        *rows,
    ]))


if __name__ == "__main__":
    main()

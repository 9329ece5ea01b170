"""Issue 5: exporting a 1-million-triangle Blender scene through the add-on's depsgraph export
(target: under 3 s on this machine). Run inside Blender:

    blender -b --factory-startup --python bench/blender_export.py

It builds the scene of the export test (tests/blender/large_scene.py: a 1 M-triangle grid
plus 10 instances of a 10 k-triangle grid), times fenestra.export.export_depsgraph (best of 3),
and writes docs/PERFORMANCE.md.
"""
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python_addon"))
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "tests" / "blender"))

import addon_utils  # noqa: E402
import bpy  # noqa: E402

import large_scene  # noqa: E402
from perf_doc import update_section  # noqa: E402


def main() -> None:
    if addon_utils.enable("fenestra", default_set=False) is None:
        sys.exit("blender_export.py: the fenestra add-on did not enable (is the core built?)")
    from fenestra.export import export_depsgraph
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    large_scene.build(scene)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    times = []
    for _ in range(3):
        start = time.perf_counter()
        exported = export_depsgraph(depsgraph)
        times.append(time.perf_counter() - start)
    best = min(times)
    print(f"exported {exported.triangle_count:,} triangles in {best:.2f} s (best of 3: {times})")
    update_section("blender_export", "\n".join([
        "## Blender scene export",
        "",
        "`fenestra.export.export_depsgraph` on a 1 M-triangle grid plus 10 instances of a",
        "10 k-triangle grid (evaluated depsgraph, world matrices, foreach_get on loop triangles).",
        "Target: a 1-million-triangle scene in under 3 s.",
        "",
        "| triangles | seconds (best of 3) | triangles per second |",
        "|---|---|---|",
        f"| {exported.triangle_count:,} | {best:.2f} | {exported.triangle_count / best / 1e6:.2f} M |",
    ]))


main()

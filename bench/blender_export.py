"""Issue 5: exporting a 1-million-triangle Blender scene through the add-on's depsgraph export
(target: under 3 s on this machine). Run inside Blender:

    blender -b --factory-startup --python bench/blender_export.py

It builds a 1 M-triangle grid plus 10 instances of a 10 k-triangle grid, times
fenestra.export.export_depsgraph (best of 3), and writes docs/PERFORMANCE.md.
"""
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python_addon"))
sys.path.insert(0, str(ROOT / "bench"))

import addon_utils  # noqa: E402
import bpy  # noqa: E402

from perf_doc import update_section  # noqa: E402


def grid(name: str, subdivisions_x: int, subdivisions_y: int) -> bpy.types.Object:
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=subdivisions_x, y_subdivisions=subdivisions_y, size=5)
    obj = bpy.context.active_object
    obj.name = name
    return obj


def main() -> None:
    if addon_utils.enable("fenestra", default_set=False) is None:
        sys.exit("blender_export.py: the fenestra add-on did not enable (is the core built?)")
    from fenestra.export import export_depsgraph
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    grid("big", 501, 1001)  # 500 x 1000 quads
    small = grid("small", 51, 101).data
    for k in range(10):
        obj = bpy.data.objects.new(f"small{k}", small)
        obj.location = (0.0, 0.0, 1.0 + k)
        scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    scene.collection.objects.link(cam)
    scene.camera = cam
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

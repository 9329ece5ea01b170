"""The 1-million-triangle export scene, built once for the test (tests/blender/
test_export_large.py) and the timing (bench/blender_export.py): one 500 x 1000 quad grid
(1 M triangles) plus 10 instances of a 50 x 100 quad mesh (10 k triangles each), and a camera."""
from __future__ import annotations

import numpy as np

TRIANGLES = 1_000_000 + 10 * 10_000


def grid_mesh(name: str, nx: int, ny: int):
    """A mesh of nx * ny quads, built with foreach_set (from_pydata is too slow here)."""
    import bpy
    xs, ys = np.meshgrid(np.arange(nx + 1, dtype=np.float32), np.arange(ny + 1, dtype=np.float32))
    co = np.column_stack([xs.ravel() * 0.01, ys.ravel() * 0.01, np.zeros(xs.size, np.float32)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    a = (j * (nx + 1) + i).ravel()
    quads = np.column_stack([a, a + 1, a + nx + 2, a + nx + 1]).astype(np.int32)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(co))
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.loops.add(quads.size)
    mesh.loops.foreach_set("vertex_index", quads.ravel())
    mesh.polygons.add(len(quads))
    mesh.polygons.foreach_set("loop_start", np.arange(0, quads.size, 4, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(quads), 4, dtype=np.int32))
    mesh.update(calc_edges=True)
    mesh.validate()
    return mesh


def build(scene) -> None:
    """Adds the grid, the instances (one shared mesh) and a camera to a Blender scene."""
    import bpy
    scene.collection.objects.link(bpy.data.objects.new("big", grid_mesh("big", 500, 1000)))
    small = grid_mesh("small", 50, 100)
    for k in range(10):
        obj = bpy.data.objects.new(f"small{k}", small)
        obj.location = (0.0, 0.0, 1.0 + k)
        scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    scene.collection.objects.link(cam)
    scene.camera = cam

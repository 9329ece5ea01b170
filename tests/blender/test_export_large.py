"""Exporting a 1-million-triangle scene: one 500 x 1000 quad grid (1 M triangles), plus 10
instances of a 10k-triangle mesh (instancing must reuse the triangulation). Its speed (issue 5:
under 3 s) is measured by bench/blender_export.py, not here: tests do not time things."""
import numpy as np
import pytest

pytestmark = pytest.mark.blender


def grid_mesh(name, nx, ny):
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


def test_one_million_triangles_with_instances(empty_file):
    import bpy
    from fenestra.export import export_depsgraph
    scene = empty_file
    big = bpy.data.objects.new("big", grid_mesh("big", 500, 1000))
    scene.collection.objects.link(big)
    small = grid_mesh("small", 50, 100)
    for k in range(10):
        obj = bpy.data.objects.new(f"small{k}", small)
        obj.location = (0.0, 0.0, 1.0 + k)
        scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    exported = export_depsgraph(bpy.context.evaluated_depsgraph_get())
    assert exported.triangle_count == 1_000_000 + 10 * 10_000
    assert exported.scene.triangle_count == 1_100_000

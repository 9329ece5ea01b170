"""Exporting a 1-million-triangle scene (tests/blender/large_scene.py): one 500 x 1000 quad
grid plus 10 instances of a 10k-triangle mesh (instancing must reuse the triangulation). Its
speed (issue 5: under 3 s) is measured by bench/blender_export.py, not here: tests do not time
things."""
import pytest

import large_scene

pytestmark = pytest.mark.blender


def test_one_million_triangles_with_instances(empty_file):
    import bpy
    from fenestra.export import export_depsgraph
    large_scene.build(empty_file)
    exported = export_depsgraph(bpy.context.evaluated_depsgraph_get())
    assert exported.triangle_count == large_scene.TRIANGLES
    assert exported.scene.triangle_count == large_scene.TRIANGLES

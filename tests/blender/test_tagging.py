"""Tagging faces as window / door / opening in Edit Mode, with undo; counts; the overlay data.

Undo in background mode: `bpy.ops.ed.undo()` works headless (the factory startup file has a
window), but only once the undo stack holds a step to return to, so the test pushes one with
`bpy.ops.ed.undo_push()` after entering Edit Mode. The tag operator's own step comes from its
bl_options {'UNDO'}: Blender pushes it when the operator finishes, as from a menu or button.
Operators called from Python push no undo step unless asked: `bpy.ops.x.y('EXEC_DEFAULT',
True, ...)` (the second positional argument is `undo`)."""
import numpy as np
import pytest

from scenes import mesh_object

pytestmark = pytest.mark.blender


def grid_object(n=4):
    """An n x n grid of unit quads on z = 0."""
    vertices = [(i, j, 0.0) for j in range(n + 1) for i in range(n + 1)]
    faces = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1,
              (j + 1) * (n + 1) + i) for j in range(n) for i in range(n)]
    return mesh_object("grid", vertices, faces)


def tags_of(obj):
    attribute = obj.data.attributes.get("fenestra_portal")
    if attribute is None:
        return None
    values = np.empty(len(obj.data.polygons), dtype=np.int32)
    attribute.data.foreach_get("value", values)
    return values


def select_faces(obj, indices):
    import bmesh
    import bpy
    bm = bmesh.from_edit_mesh(obj.data)
    bm.faces.ensure_lookup_table()
    for face in bm.faces:
        face.select_set(face.index in indices)
    bm.select_flush_mode()
    bmesh.update_edit_mesh(obj.data)
    assert bpy.context.mode == "EDIT_MESH"


def edit(obj):
    import bpy
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="FACE")


def test_tag_clear_and_counts(empty_file):
    import bpy
    from fenestra.operators import portal_counts
    obj = grid_object()
    assert tags_of(obj) is None
    assert not bpy.ops.fenestra.tag_faces.poll()  # Object Mode
    edit(obj)
    select_faces(obj, {0, 1, 2})
    assert bpy.ops.fenestra.tag_faces(kind="WINDOW") == {"FINISHED"}
    select_faces(obj, {5})
    bpy.ops.fenestra.tag_faces(kind="DOOR")
    select_faces(obj, {10, 11})
    bpy.ops.fenestra.tag_faces(kind="OPENING")
    assert portal_counts(obj) == {0: 10, 1: 3, 2: 1, 3: 2}  # read from the edit mesh
    select_faces(obj, {1})
    bpy.ops.fenestra.tag_faces(kind="NONE")
    bpy.ops.object.mode_set(mode="OBJECT")
    attribute = obj.data.attributes["fenestra_portal"]
    assert (attribute.domain, attribute.data_type) == ("FACE", "INT")
    expected = np.zeros(16, dtype=np.int32)
    expected[[0, 2]] = 1
    expected[5] = 2
    expected[[10, 11]] = 3
    np.testing.assert_array_equal(tags_of(obj), expected)
    assert portal_counts(obj) == {0: 11, 1: 2, 2: 1, 3: 2}  # from the attribute


def test_select_tagged(empty_file):
    import bmesh
    import bpy
    obj = grid_object()
    edit(obj)
    select_faces(obj, {3, 7})
    bpy.ops.fenestra.tag_faces(kind="DOOR")
    select_faces(obj, set())
    bpy.ops.fenestra.select_tagged(kind="DOOR")
    bm = bmesh.from_edit_mesh(obj.data)
    assert {f.index for f in bm.faces if f.select} == {3, 7}
    bpy.ops.object.mode_set(mode="OBJECT")


def test_nothing_selected_is_reported(empty_file):
    import bpy
    obj = grid_object()
    edit(obj)
    select_faces(obj, set())
    assert bpy.ops.fenestra.tag_faces(kind="WINDOW") == {"CANCELLED"}
    bpy.ops.object.mode_set(mode="OBJECT")


def test_undo(empty_file):
    import bpy
    assert "UNDO" in bpy.types.FENESTRA_OT_tag_faces.bl_options
    obj = grid_object()
    edit(obj)
    select_faces(obj, {0, 1})
    bpy.ops.ed.undo_push(message="selected")
    bpy.ops.fenestra.tag_faces("EXEC_DEFAULT", True, kind="WINDOW")
    select_faces(obj, {4})
    bpy.ops.ed.undo_push(message="selected more")
    bpy.ops.fenestra.tag_faces("EXEC_DEFAULT", True, kind="OPENING")
    from fenestra.operators import portal_counts
    assert portal_counts(obj) == {0: 13, 1: 2, 2: 0, 3: 1}
    bpy.ops.ed.undo()  # back before the OPENING tag
    bpy.ops.ed.undo()  # back before the re-selection
    obj = bpy.data.objects["grid"]
    assert portal_counts(obj)[3] == 0 and portal_counts(obj)[1] == 2
    bpy.ops.ed.undo()  # back before the WINDOW tag
    assert portal_counts(bpy.data.objects["grid"])[1] == 0
    bpy.ops.ed.redo()
    assert portal_counts(bpy.data.objects["grid"])[1] == 2
    bpy.ops.object.mode_set(mode="OBJECT")
    assert tags_of(bpy.data.objects["grid"]).tolist().count(1) == 2


def test_overlay_geometry(empty_file):
    import bpy
    from fenestra.overlay import tagged_triangles
    obj = grid_object()
    obj.location = (10.0, 0.0, 0.0)
    bpy.context.view_layer.update()
    edit(obj)
    select_faces(obj, {0, 15})
    bpy.ops.fenestra.tag_faces(kind="WINDOW")
    select_faces(obj, {6})
    bpy.ops.fenestra.tag_faces(kind="OPENING")
    in_edit = tagged_triangles(obj)
    assert sorted(in_edit) == [1, 3]
    assert in_edit[1].shape == (2 * 2 * 3, 3) and in_edit[3].shape == (2 * 3, 3)
    bpy.ops.object.mode_set(mode="OBJECT")
    in_object = tagged_triangles(obj, bpy.context.evaluated_depsgraph_get())
    assert sorted(in_object) == [1, 3]
    for tag in (1, 3):
        assert in_object[tag].shape == in_edit[tag].shape
        np.testing.assert_allclose(np.sort(in_object[tag], axis=0), np.sort(in_edit[tag], axis=0))
    assert in_object[1][:, 0].min() >= 10.0  # world space
    bpy.context.window_manager.fenestra_show_tags = False  # the toggle (no handler headless)
    bpy.context.window_manager.fenestra_show_tags = True


def test_counts_and_overlay_are_cached_until_a_change(empty_file, monkeypatch):
    """The panel redraws often and, in Edit Mode, counting loops over every face in Python: the
    counts (and the overlays' triangles) are kept until a tag operator, a depsgraph update of
    geometry or transforms, an undo or redo, or a file load."""
    import bpy
    from fenestra import caches, operators, overlay
    counted = []
    count = operators._count_tags
    monkeypatch.setattr(operators, "_count_tags", lambda obj: counted.append(1) or count(obj))
    obj = grid_object()
    edit(obj)
    select_faces(obj, {0, 1})
    bpy.ops.ed.undo_push(message="selected")
    for _ in range(3):
        assert operators.portal_counts(obj)[1] == 0
    assert len(counted) == 1  # once for three redraws
    bpy.ops.fenestra.tag_faces("EXEC_DEFAULT", True, kind="WINDOW")
    assert operators.portal_counts(obj)[1] == 2 and len(counted) == 2
    bpy.ops.ed.undo()
    obj = bpy.data.objects["grid"]
    assert operators.portal_counts(obj)[1] == 0 and len(counted) == 3
    bpy.ops.object.mode_set(mode="OBJECT")

    def cached():
        overlay._cache["grid"] = []  # as a draw leaves it
        operators.portal_counts(obj)
        return bool(overlay._cache) and bool(operators._counts)

    assert cached()
    obj.location.x += 1.0
    bpy.context.view_layer.update()
    assert not overlay._cache and not operators._counts
    assert cached()
    bpy.ops.wm.read_homefile(use_empty=True)
    assert not overlay._cache and not operators._counts
    assert operators._counts in caches._caches and overlay._lux_cache in caches._caches

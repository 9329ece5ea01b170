"""A viewport overlay that tints tagged faces by kind (window blue, door orange, opening green),
in Object and Edit Mode. Drawn with the `gpu` module from a SpaceView3D draw handler; toggled
by `window_manager.fenestra_show_tags` (the Fenestra sidebar panel)."""
from __future__ import annotations

import bmesh
import bpy
import numpy as np

from .properties import PORTAL_ATTRIBUTE

COLOURS = {1: (0.15, 0.45, 1.0, 0.45), 2: (1.0, 0.55, 0.1, 0.45), 3: (0.2, 0.85, 0.3, 0.45)}

DEPTH_BIAS = 2e-5  # in normalized device depth (-1..1)

_handle = None
_cache: dict = {}  # object name -> [(tag, GPUBatch)]; cleared on geometry/transform updates


def tagged_triangles(obj, depsgraph=None) -> dict[int, np.ndarray]:
    """World-space triangle corners (3 rows per triangle) of the tagged faces, per tag value."""
    out: dict[int, np.ndarray] = {}
    if obj.type != "MESH":
        return out
    matrix = np.array([list(r) for r in obj.matrix_world], dtype=np.float64)
    if obj.mode == "EDIT":
        bm = bmesh.from_edit_mesh(obj.data)
        layer = bm.faces.layers.int.get(PORTAL_ATTRIBUTE)
        if layer is None:
            return out
        corners: dict[int, list] = {}
        for face in bm.faces:
            tag = face[layer]
            if tag in COLOURS and not face.hide:
                co = [v.co[:] for v in face.verts]
                for i in range(1, len(co) - 1):  # a fan: enough for a tint
                    corners.setdefault(tag, []).extend((co[0], co[i], co[i + 1]))
        local = {k: np.asarray(v, dtype=np.float64) for k, v in corners.items()}
    else:
        evaluated = obj.evaluated_get(depsgraph) if depsgraph is not None else obj
        mesh = evaluated.data
        attribute = mesh.attributes.get(PORTAL_ATTRIBUTE)
        if attribute is None or attribute.domain != "FACE" or attribute.data_type != "INT":
            return out
        tags = np.empty(len(mesh.polygons), dtype=np.int32)
        attribute.data.foreach_get("value", tags)
        if not tags.any():
            return out
        mesh.calc_loop_triangles()
        n = len(mesh.loop_triangles)
        tris = np.empty(n * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", tris)
        polygon = np.empty(n, dtype=np.int32)
        mesh.loop_triangles.foreach_get("polygon_index", polygon)
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3).astype(np.float64)
        tri_tags = tags[polygon]
        tris = tris.reshape(-1, 3)
        local = {int(k): co[tris[tri_tags == k].ravel()] for k in COLOURS if (tri_tags == k).any()}
    for tag, points in local.items():
        out[tag] = (points @ matrix[:3, :3].T + matrix[:3, 3]).astype(np.float32)
    return out


def _shader():
    import gpu
    for name in ("UNIFORM_COLOR", "3D_UNIFORM_COLOR"):
        try:
            return gpu.shader.from_builtin(name)
        except (ValueError, TypeError):
            continue
    return None


def _draw() -> None:
    context = bpy.context
    wm = context.window_manager
    if not getattr(wm, "fenestra_show_tags", False):
        return
    import gpu
    from gpu_extras.batch import batch_for_shader
    shader = _shader()
    if shader is None:
        return
    depsgraph = context.evaluated_depsgraph_get()
    gpu.state.blend_set("ALPHA")
    gpu.state.depth_test_set("LESS_EQUAL")
    gpu.state.depth_mask_set(False)
    gpu.matrix.push_projection()
    # Pull the tint toward the viewer by a constant in normalized depth (z' = z - bias * w in
    # clip space, so perspective and orthographic views alike): the tagged faces themselves
    # are drawn at the same depth and would otherwise z-fight with it.
    from mathutils import Matrix
    bias = Matrix.Identity(4)
    bias[2][3] = -DEPTH_BIAS
    gpu.matrix.load_projection_matrix(bias @ gpu.matrix.get_projection_matrix())
    try:
        for obj in context.visible_objects:
            if obj.type != "MESH":
                continue
            key = obj.name
            if key not in _cache:
                _cache[key] = [(tag, batch_for_shader(shader, "TRIS", {"pos": points}))
                               for tag, points in tagged_triangles(obj, depsgraph).items()]
            for tag, batch in _cache[key]:
                shader.bind()
                shader.uniform_float("color", COLOURS[tag])
                batch.draw(shader)
    finally:
        gpu.matrix.pop_projection()
        gpu.state.depth_mask_set(True)
        gpu.state.depth_test_set("NONE")
        gpu.state.blend_set("NONE")


@bpy.app.handlers.persistent
def _on_depsgraph_update(_scene, depsgraph) -> None:
    for update in depsgraph.updates:
        if update.is_updated_geometry or update.is_updated_transform:
            _cache.clear()
            return


def _redraw_views() -> None:
    wm = bpy.context.window_manager
    for window in getattr(wm, "windows", []):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _toggle(_wm, _context) -> None:
    _cache.clear()
    _redraw_views()


def register() -> None:
    global _handle
    bpy.types.WindowManager.fenestra_show_tags = bpy.props.BoolProperty(
        name="Show Tags", default=True, update=_toggle,
        description="Tint faces tagged as window (blue), door (orange) or opening (green)")
    if not bpy.app.background:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), "WINDOW", "POST_VIEW")
    if _on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph_update)


def unregister() -> None:
    global _handle
    if _on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_on_depsgraph_update)
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    del bpy.types.WindowManager.fenestra_show_tags
    _cache.clear()

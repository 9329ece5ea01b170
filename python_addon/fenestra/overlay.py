"""Viewport overlays, drawn with the `gpu` module from SpaceView3D draw handlers:

- tagged faces tinted by kind (window blue, door orange, opening green), in Object and Edit
  Mode; toggled by `window_manager.fenestra_show_tags`;
- sensor grids in false colour by their illuminance (the face attribute fenestra_lux written by
  a render), on a log scale shared by all visible grids, with a legend giving the range in lux
  (blf); toggled by `window_manager.fenestra_show_lux`.

Both toggles are in the Fenestra sidebar panel."""
from __future__ import annotations

import bmesh
import bpy
import numpy as np

from . import caches
from .false_colour import colour_map
from .properties import LUX_ATTRIBUTE, PORTAL_ATTRIBUTE

COLOURS = {1: (0.15, 0.45, 1.0, 0.45), 2: (1.0, 0.55, 0.1, 0.45), 3: (0.2, 0.85, 0.3, 0.45)}

DEPTH_BIAS = 2e-5  # in normalized device depth (-1..1)

_handle = None
_lux_handles: list = []
_cache = caches.new_cache()  # object name -> [(tag, GPUBatch)]
_lux_cache = caches.new_cache()  # object name -> (world triangle corners, lux per corner)

LUX_ALPHA = 0.85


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


def _shader(names=("UNIFORM_COLOR", "3D_UNIFORM_COLOR")):
    import gpu
    for name in names:
        try:
            return gpu.shader.from_builtin(name)
        except (ValueError, TypeError):
            continue
    return None


# -- sensor grids in false colour -------------------------------------------------------------

def lux_scale(values: np.ndarray) -> tuple[float, float]:
    """The (low, high) ends of the log scale: the positive minimum and the maximum; a
    constant (or all-zero) set gets one decade around its value."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        return 1.0, 10.0
    lo, hi = float(v.min()), float(v.max())
    if not hi > lo * 1.0001:
        centre = np.sqrt(lo * hi)
        lo, hi = centre / np.sqrt(10.0), centre * np.sqrt(10.0)
    return lo, hi


def lux_position(values, lo: float, hi: float) -> np.ndarray:
    """Where values fall on the log scale lo..hi, 0..1 (0 for zero and below)."""
    v = np.asarray(values, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (np.log10(np.maximum(v, 1e-30)) - np.log10(lo)) / (np.log10(hi) - np.log10(lo))
    return np.where(v > 0, np.clip(t, 0.0, 1.0), 0.0)


def sensor_lux_triangles(obj):
    """(world-space triangle corners (3 rows per triangle), the lux of each corner's face) of
    a sensor grid in Object Mode with a fenestra_lux result, or None."""
    if obj.type != "MESH" or obj.mode == "EDIT" or not obj.fenestra.is_sensor_grid:
        return None
    mesh = obj.data
    attribute = mesh.attributes.get(LUX_ATTRIBUTE)
    if attribute is None or attribute.domain != "FACE" or attribute.data_type != "FLOAT" or \
            len(attribute.data) != len(mesh.polygons) or not len(mesh.polygons):
        return None
    lux = np.empty(len(mesh.polygons), dtype=np.float32)
    attribute.data.foreach_get("value", lux)
    mesh.calc_loop_triangles()
    n = len(mesh.loop_triangles)
    tris = np.empty(n * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    polygon = np.empty(n, dtype=np.int32)
    mesh.loop_triangles.foreach_get("polygon_index", polygon)
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3).astype(np.float64)
    matrix = np.array([list(r) for r in obj.matrix_world], dtype=np.float64)
    points = co[tris] @ matrix[:3, :3].T + matrix[:3, 3]
    return points.astype(np.float32), np.repeat(lux[polygon], 3)


def _visible_lux(context) -> dict:
    out = {}
    for obj in context.visible_objects:
        if obj.type != "MESH" or not obj.fenestra.is_sensor_grid:
            continue
        key = obj.name
        if key not in _lux_cache:
            _lux_cache[key] = sensor_lux_triangles(obj)
        if _lux_cache[key] is not None:
            out[key] = _lux_cache[key]
    return out


def _shown_lux(context) -> dict:
    """The sensor grids with lux to draw, when the overlay is on; else empty."""
    if not getattr(context.window_manager, "fenestra_show_lux", False):
        return {}
    return _visible_lux(context)


def _draw_lux() -> None:
    context = bpy.context
    grids = _shown_lux(context)
    if not grids:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader
    from mathutils import Matrix
    shader = _shader(("SMOOTH_COLOR", "3D_SMOOTH_COLOR"))
    if shader is None:
        return
    lo, hi = lux_scale(np.concatenate([lux for _p, lux in grids.values()]))
    gpu.state.blend_set("ALPHA")
    gpu.state.depth_test_set("LESS_EQUAL")
    gpu.state.depth_mask_set(False)
    gpu.matrix.push_projection()
    bias = Matrix.Identity(4)
    bias[2][3] = -2 * DEPTH_BIAS  # over the grid's own faces (see _draw)
    gpu.matrix.load_projection_matrix(bias @ gpu.matrix.get_projection_matrix())
    try:
        for points, lux in grids.values():
            colours = np.empty((len(lux), 4), dtype=np.float32)
            colours[:, :3] = colour_map(lux_position(lux, lo, hi))
            colours[:, 3] = LUX_ALPHA
            batch = batch_for_shader(shader, "TRIS", {"pos": points, "color": colours})
            batch.draw(shader)
    finally:
        gpu.matrix.pop_projection()
        gpu.state.depth_mask_set(True)
        gpu.state.depth_test_set("NONE")
        gpu.state.blend_set("NONE")


def format_lux(value: float) -> str:
    if value >= 100:
        return f"{value:,.0f} lx"
    return f"{value:.3g} lx"


def legend_text(values) -> str:
    """The title over the colour bar, whose ends are labelled with the scale's range: the
    values' own range, unless they are all one value (lux_scale spreads a decade around it)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size and v.min() == v.max():
        return f"Illuminance {format_lux(float(v.min()))} everywhere (log scale)"
    return "Illuminance (log scale)"


def _draw_lux_legend() -> None:
    """The colour bar and the range, in the bottom-left corner of the 3D view."""
    context = bpy.context
    grids = _shown_lux(context)
    if not grids:
        return
    import blf
    import gpu
    from gpu_extras.batch import batch_for_shader
    shader = _shader(("SMOOTH_COLOR", "2D_SMOOTH_COLOR"))
    if shader is None:
        return
    values = np.concatenate([lux for _p, lux in grids.values()])
    lo, hi = lux_scale(values)
    scale = context.preferences.system.ui_scale
    x0, y0 = 20 * scale, 20 * scale
    width, height, steps = 200 * scale, 12 * scale, 32
    xs = np.linspace(x0, x0 + width, steps + 1)
    colours = colour_map(np.linspace(0.0, 1.0, steps + 1))
    pos, col = [], []
    for i in range(steps):
        a, b = xs[i], xs[i + 1]
        ca, cb = (*colours[i], 1.0), (*colours[i + 1], 1.0)
        pos += [(a, y0), (b, y0), (b, y0 + height), (a, y0), (b, y0 + height), (a, y0 + height)]
        col += [ca, cb, cb, ca, cb, ca]
    gpu.state.blend_set("ALPHA")
    batch_for_shader(shader, "TRIS", {"pos": pos, "color": col}).draw(shader)
    gpu.state.blend_set("NONE")
    font = 0
    try:
        blf.size(font, int(11 * scale))
    except TypeError:  # Blender before 3.4 wants the dpi
        blf.size(font, int(11 * scale), 72)
    blf.color(font, 1.0, 1.0, 1.0, 1.0)
    blf.enable(font, blf.SHADOW)
    blf.shadow(font, 3, 0.0, 0.0, 0.0, 1.0)
    blf.position(font, x0, y0 + height + 6 * scale, 0)
    blf.draw(font, legend_text(values))
    text_y = y0 - 14 * scale
    blf.position(font, x0, text_y, 0)
    blf.draw(font, format_lux(lo))
    label = format_lux(hi)
    w, _h = blf.dimensions(font, label)
    blf.position(font, x0 + width - w, text_y, 0)
    blf.draw(font, label)
    blf.disable(font, blf.SHADOW)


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


def _redraw_views() -> None:
    wm = bpy.context.window_manager
    for window in getattr(wm, "windows", []):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _toggle(_wm, _context) -> None:
    caches.clear_all()
    _redraw_views()


def register() -> None:
    global _handle
    bpy.types.WindowManager.fenestra_show_tags = bpy.props.BoolProperty(
        name="Show Tags", default=True, update=_toggle,
        description="Tint faces tagged as window (blue), door (orange) or opening (green)")
    bpy.types.WindowManager.fenestra_show_lux = bpy.props.BoolProperty(
        name="Show Illuminance", default=True, update=_toggle,
        description="Draw sensor grids in false colour by their illuminance (fenestra_lux, "
                    "after a render), with the range in lux")
    if not bpy.app.background:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), "WINDOW", "POST_VIEW")
        _lux_handles.append(bpy.types.SpaceView3D.draw_handler_add(
            _draw_lux, (), "WINDOW", "POST_VIEW"))
        _lux_handles.append(bpy.types.SpaceView3D.draw_handler_add(
            _draw_lux_legend, (), "WINDOW", "POST_PIXEL"))


def unregister() -> None:
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    while _lux_handles:
        bpy.types.SpaceView3D.draw_handler_remove(_lux_handles.pop(), "WINDOW")
    del bpy.types.WindowManager.fenestra_show_tags
    del bpy.types.WindowManager.fenestra_show_lux

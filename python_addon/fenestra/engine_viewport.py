"""Rendered shading in the 3D view: `view_update` and `view_draw` of the FENESTRA engine.

view_update (main thread, on depsgraph changes) exports the scene again when something that
changes the light does (geometry, transforms, materials, lights, world, the Fenestra settings);
selection (in Object and Edit Mode), the camera object and sensor grids do not. While a scene
is being built (a BVH build cannot be cancelled), changes only mark the scene out of date: the
export waits until the build ends (view_draw, on the redraw that its end triggers), so dragging an object costs one export
and one build at a time, not one of each per depsgraph update. view_draw (main thread, on every redraw)
turns the 3D view into a pinhole camera (viewport.view_frame), hands a new scene or a new view to
the background render (viewport.ViewportRender), and draws its latest image with the `gpu`
module: linear RGB times the exposure, a scene-linear texture that Blender's view transform
(Filmic, Standard, ...) maps to the display; or, with the Ray Entries display, the heat map of
where emitted rays land (entry_map). A timer, not a redraw loop, asks for a redraw when a
new pass is ready, so an idle view costs nothing and the UI stays responsive.
"""
from __future__ import annotations

import weakref

import bpy
import numpy as np

from .entry_map import caption, entry_map
from .export import export_depsgraph
from .false_colour import srgb_to_linear
from .progressive import auto_exposure, format_stats, relative_noise
from .viewport import ViewportRender, view_frame

REDRAW_INTERVAL = 0.1  # seconds between checks for a new pass

_renders: "weakref.WeakSet[ViewportRender]" = weakref.WeakSet()

# Settings that change the image only through the exposure or the film's size: no new scene.
_DISPLAY_ONLY = {"use_auto_exposure", "exposure", "viewport_pixel_size", "viewport_pass_limit",
                 "viewport_time_limit", "time_limit", "pass_limit", "viewport_display"}


def _settings_signature(scene, depsgraph) -> tuple:
    """What can change the light without an update of the object itself: the Fenestra settings
    (without the display-only ones), the world and its settings, which objects are visible
    and which of them are sensor grids."""
    def props(group, skip=()):
        if group is None:
            return ()
        out = []
        for prop in group.bl_rna.properties:
            name = prop.identifier
            if name in ("rna_type", "name") or name in skip:
                continue
            value = getattr(group, name)
            if hasattr(value, "name") and hasattr(value, "bl_rna"):  # a pointer: its name
                value = value.name
            elif not isinstance(value, (int, float, str, bool)):
                try:
                    value = tuple(value)
                except TypeError:
                    value = str(value)
            out.append((name, value))
        return tuple(out)

    world = scene.world
    objects = frozenset((o.name, _is_sensor_grid(o)) for o in depsgraph.objects)
    return (props(scene.fenestra, _DISPLAY_ONLY),
            world.name if world is not None else None,
            props(world.fenestra) if world is not None else (),
            objects)


def _is_sensor_grid(obj) -> bool:
    return obj.type == "MESH" and getattr(obj.fenestra, "is_sensor_grid", False)


def scene_changed(depsgraph, signature) -> tuple[bool, tuple]:
    """(whether the depsgraph's updates change the rendered light, the new signature)."""
    new_signature = _settings_signature(depsgraph.scene, depsgraph)
    if new_signature != signature:
        return True, new_signature
    for update in depsgraph.updates:
        data = update.id
        if isinstance(data, bpy.types.Object):
            original = data.original if hasattr(data, "original") else data
            if original.type == "CAMERA" or _is_sensor_grid(original):
                continue
            if update.is_updated_geometry or update.is_updated_transform:
                return True, new_signature
            # A selection change in Edit Mode comes as a shading update of the object (its
            # selection is drawn); what an edit changes in the light comes as geometry.
            if update.is_updated_shading and original.mode != "EDIT":
                return True, new_signature
        elif isinstance(data, (bpy.types.Material, bpy.types.World, bpy.types.Light,
                               bpy.types.NodeTree, bpy.types.Image, bpy.types.Collection)):
            return True, new_signature
    return False, new_signature


def _redraw_rendered_views() -> None:
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type != "VIEW_3D" or area.spaces.active.shading.type != "RENDERED":
                continue
            for region in area.regions:
                if region.type == "WINDOW":
                    region.tag_redraw()


def _rendered_views_exist() -> bool:
    wm = bpy.context.window_manager
    for window in getattr(wm, "windows", []):
        if window.scene.render.engine != "FENESTRA":
            continue
        for area in window.screen.areas:
            if area.type == "VIEW_3D" and area.spaces.active.shading.type == "RENDERED":
                return True
    return False


def _redraw_timer():
    """Asks for a redraw of the rendered 3D views when a render has something new to show;
    stops renders whose views are gone (a safety net: the engine's __del__ stops them)."""
    renders = list(_renders)
    if not renders:
        return None  # unregisters the timer; the next viewport render registers it again
    try:
        if not _rendered_views_exist():
            stop_all()
            return None
        if any(r.serial != r.drawn_serial for r in renders):
            _redraw_rendered_views()
    except (AttributeError, ReferenceError, RuntimeError):
        pass
    return REDRAW_INTERVAL


def _track(render: ViewportRender) -> None:
    _renders.add(render)
    if not bpy.app.timers.is_registered(_redraw_timer):
        bpy.app.timers.register(_redraw_timer, first_interval=REDRAW_INTERVAL, persistent=True)


def stop_all() -> None:
    for render in list(_renders):
        render.stop()
        _renders.discard(render)


@bpy.app.handlers.persistent
def _on_load_pre(*_args) -> None:
    stop_all()


def display_pixels(snapshot, settings) -> tuple[np.ndarray, str]:
    """What the viewport shows of `snapshot` for the render settings: (H, W, 3) float32
    scene-linear pixels, row 0 at the top, and a caption for the header."""
    if settings.viewport_display == "RAY_ENTRIES":
        entries = entry_map(snapshot.entries)
        # The viewport applies the scene's view transform to whatever the engine draws (with
        # bind_display_space_shader or without: measured in Blender 3.4 under Xvfb), so the
        # map's sRGB colours go in decoded: exact under Standard, a little lifted by Filmic.
        return srgb_to_linear(entries.rgb), caption(entries)
    if settings.use_auto_exposure:
        exposure = auto_exposure(snapshot.luminance)
    else:
        exposure = settings.exposure
    return snapshot.rgb * np.float32(exposure), ""


HALF_MAX = 65504.0  # the largest finite half float


def texture_rgba(rgb: np.ndarray) -> np.ndarray:
    """(H, W, 3) pixels, row 0 at the top -> (H, W, 4) float32 for an RGBA16F texture: bottom
    row first, opaque, within the half-float range. Exposed sun-disc pixels pass 65504 and would
    become inf (then NaN in the view transform); any view transform shows them white long
    before, so clamping changes nothing visible. Half floats halve the upload, as Cycles'
    viewport does."""
    h, w, _ = rgb.shape
    pixels = np.empty((h, w, 4), dtype=np.float32)
    pixels[..., :3] = np.clip(np.nan_to_num(rgb[::-1], nan=0.0, posinf=HALF_MAX,
                                            neginf=-HALF_MAX), -HALF_MAX, HALF_MAX)
    pixels[..., 3] = 1.0
    return pixels


class _Texture:
    """The last uploaded image (a GPU texture) and where it goes in the region."""

    def __init__(self, rgb: np.ndarray, frame, key):
        import gpu
        h, w, _ = rgb.shape
        pixels = texture_rgba(rgb)
        buffer = gpu.types.Buffer("FLOAT", pixels.size)
        np.frombuffer(buffer, dtype=np.float32)[:] = pixels.ravel()
        self.texture = gpu.types.GPUTexture((w, h), format="RGBA16F", data=buffer)
        self.frame = frame
        self.key = key

    def draw(self) -> None:
        from gpu_extras.presets import draw_texture_2d
        x0, y0, x1, y1 = self.frame.rect
        draw_texture_2d(self.texture, (x0, y0), x1 - x0, y1 - y0)


class ViewportMixin:
    """view_update / view_draw for the engine class (engine.py)."""

    # Attributes set lazily (a RenderEngine is constructed by Blender).
    def _vp(self) -> ViewportRender:
        render = getattr(self, "_fenestra_viewport", None)
        if render is None:
            from .engine import session_options
            settings = bpy.context.scene.fenestra
            render = ViewportRender(session_options(settings), settings.viewport_pass_limit,
                                    settings.viewport_time_limit)
            self._fenestra_viewport = render
            self._fenestra_pending_scene = None
            self._fenestra_scene_dirty = False  # changed since the last export
            self._fenestra_signature = None
            self._fenestra_texture = None
            self._fenestra_message = ""
            self._fenestra_caption = ""
            _track(render)
        return render

    def view_update(self, context, depsgraph):
        render = self._vp()
        first = self._fenestra_signature is None
        changed, self._fenestra_signature = scene_changed(depsgraph, self._fenestra_signature)
        settings = depsgraph.scene.fenestra
        render.set_limits(settings.viewport_pass_limit, settings.viewport_time_limit)
        if first or changed:
            self._fenestra_scene_dirty = True
        self._export_when_due(render, depsgraph)

    def _export_when_due(self, render: ViewportRender, depsgraph) -> None:
        """Exports the scene for the next rebuild if it changed and no build is in flight."""
        if not self._fenestra_scene_dirty or render.building:
            return
        self._fenestra_scene_dirty = False
        try:
            exported = export_depsgraph(depsgraph, camera_required=False)
        except (ValueError, RuntimeError, OSError) as error:
            self._fenestra_pending_scene = None
            self._fenestra_texture = None
            render.fail(str(error))
            return
        self._fenestra_pending_scene = exported.scene
        self._fenestra_message = "; ".join(exported.warnings)

    def view_draw(self, context, depsgraph):
        render = self._vp()
        scene = depsgraph.scene
        settings = scene.fenestra
        region, rv3d = context.region, context.region_data
        frame = view_frame([list(r) for r in rv3d.view_matrix],
                           [list(r) for r in rv3d.window_matrix], region.width, region.height,
                           1.0 / int(settings.viewport_pixel_size))
        if frame is None:
            self.update_stats("", "Fenestra: orthographic views are not supported; switch to "
                                  "a perspective view (View > Perspective/Orthographic)")
            return
        self._export_when_due(render, depsgraph)  # a change deferred while a build ran
        if self._fenestra_pending_scene is not None:
            from .engine import session_options
            render.rebuild(self._fenestra_pending_scene, frame, session_options(settings))
            self._fenestra_pending_scene = None
            self._fenestra_texture = None
        else:
            render.set_view(frame)

        self._upload(render, settings)
        texture = self._fenestra_texture
        if texture is not None:
            import gpu
            gpu.state.blend_set("ALPHA_PREMULT")
            self.bind_display_space_shader(scene)
            texture.draw()
            self.unbind_display_space_shader()
            gpu.state.blend_set("NONE")
        render.status_text = self._status(render)
        self.update_stats("", render.status_text)

    def _upload(self, render: ViewportRender, settings) -> None:
        serial = render.serial
        render.drawn_serial = serial
        old = self._fenestra_texture
        # The display settings are in the key: changing them uploads again, restarts nothing.
        key = (serial, settings.use_auto_exposure, settings.exposure, settings.viewport_display)
        if old is not None and old.key == key:
            return
        snapshot = render.snapshot()
        if snapshot is None or snapshot.stats["passes"] == 0:
            return  # keep the last image until the new view has a pass
        pixels, self._fenestra_caption = display_pixels(snapshot, settings)
        self._fenestra_texture = _Texture(pixels, snapshot.frame, key)
        self._fenestra_stats = snapshot.stats
        self._fenestra_noise = relative_noise(snapshot.luminance, snapshot.error)

    def _status(self, render: ViewportRender) -> str:
        state = render.state
        if state == "error":
            return f"Fenestra: {render.error}"
        if state == "building":
            return "Fenestra: building the scene"
        stats = getattr(self, "_fenestra_stats", None)
        if stats is None:
            return "Fenestra: starting"
        text = format_stats(stats, self._fenestra_noise)
        if self._fenestra_caption:
            text += f" | {self._fenestra_caption}"
        if state == "done":
            text += " | done"
        if self._fenestra_message:
            text += f" | {self._fenestra_message}"
        return text

    def _stop_viewport(self) -> None:
        render = getattr(self, "_fenestra_viewport", None)
        if render is not None:
            render.stop()
            _renders.discard(render)
            self._fenestra_viewport = None
        self._fenestra_texture = None

    def __del__(self):
        # Blender frees the engine when the view leaves Rendered shading, the file is closed or
        # the engine changes: end the worker (it never touches Blender data, so one still
        # building a BVH may finish on its own objects).
        try:
            self._stop_viewport()
        except (AttributeError, ReferenceError):
            pass


def register() -> None:
    if _on_load_pre not in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.append(_on_load_pre)


def unregister() -> None:
    stop_all()
    if bpy.app.timers.is_registered(_redraw_timer):
        bpy.app.timers.unregister(_redraw_timer)
    if _on_load_pre in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.remove(_on_load_pre)

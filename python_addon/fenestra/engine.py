"""The render engine `FENESTRA`: final renders (F12, `blender -b file.blend -E FENESTRA -f 1`)
and Rendered shading in the 3D view (engine_viewport.py).

The depsgraph is exported to an fx.Scene, a progressive fx.Session runs in a worker thread
within the time/pass budget of the render settings, and the result is published about once a
second: Combined (scene-linear RGB times the exposure), Luminance (absolute cd/m²) and Noise
(the standard error of the luminance, cd/m²).
"""
from __future__ import annotations

import queue
import threading
import time

import numpy as np

import bpy

from . import _core, caches
from .engine_viewport import ViewportMixin
from .export import export_depsgraph
from .progressive import Budget, auto_exposure, format_stats, relative_noise, run_progressive
from .properties import LUX_ATTRIBUTE

PASSES = (("Luminance", 1, "X", "VALUE"), ("Noise", 1, "X", "VALUE"))

# Sensor results on their way to the meshes. F12 runs render() and then the render_complete or
# render_cancel handler in Blender's render job thread, where Blender data must not be changed.
# So render() collects {object name: lux per face} in _rendered; the handler, once the job no
# longer reads the scene, only moves that batch to _ready; a main-thread timer (_lux_timer)
# writes it as the face attribute fenestra_lux. A blocking render (`-b -f 1`, a script's
# bpy.ops.render.render()) runs in the main thread, where no timer fires: the handler writes.
LUX_TIMER_INTERVAL = 0.25  # seconds
_rendered: dict[str, np.ndarray] = {}
_rendered_lock = threading.Lock()
_ready: "queue.Queue[dict[str, np.ndarray]]" = queue.Queue()


def session_options(settings) -> dict:
    return dict(emission=settings.emission,
                defensive=settings.defensive if settings.use_defensive else None,
                seed=settings.seed, threads=settings.threads,
                rays_per_pass=settings.rays_per_pass, sky_samples=settings.sky_samples,
                direct_passes=settings.direct_passes, guiding=settings.guiding,
                learned_roulette=settings.learned_roulette, aim_at_glass=settings.aim_at_glass)


def store_lux(object_name: str, lux: np.ndarray | None) -> str | None:
    """Writes `lux` (one value per face) to the object's mesh as the FLOAT face attribute
    fenestra_lux; None removes an older one. Returns a warning, or None."""
    obj = bpy.data.objects.get(object_name)
    if obj is None or obj.type != "MESH":
        return f"sensor grid '{object_name}' no longer exists"
    mesh = obj.data
    if obj.mode == "EDIT":
        return f"sensor grid '{object_name}' is in Edit Mode: illuminance not stored"
    if lux is None:
        if LUX_ATTRIBUTE in mesh.attributes:
            mesh.attributes.remove(mesh.attributes[LUX_ATTRIBUTE])
            mesh.update()
            caches.clear_all()
        return None
    if len(mesh.polygons) != len(lux):
        return (f"sensor grid '{object_name}': {len(lux)} sensors but the mesh has "
                f"{len(mesh.polygons)} faces (a modifier changes them): illuminance not stored")
    attribute = mesh.attributes.get(LUX_ATTRIBUTE)
    if attribute is not None and (attribute.domain != "FACE" or attribute.data_type != "FLOAT"):
        mesh.attributes.remove(attribute)
        attribute = None
    if attribute is None:
        attribute = mesh.attributes.new(LUX_ATTRIBUTE, "FLOAT", "FACE")
    attribute.data.foreach_set("value", np.asarray(lux, dtype=np.float32))
    mesh.update()
    caches.clear_all()  # the false-colour overlay's triangles
    return None


def flush_pending_lux() -> list[str]:
    """Writes the sensor results of finished renders (main thread only); returns the
    problems, also printed."""
    problems = []
    for batch in _take_ready():
        for name, lux in batch.items():
            try:
                problem = store_lux(name, lux)
            except (ReferenceError, RuntimeError, ValueError) as error:  # never stop the timer
                problem = f"sensor grid '{name}': {error}"
            if problem:
                problems.append(problem)
    for problem in problems:
        print(f"Fenestra: {problem}")
    return problems


def _take_ready() -> list[dict[str, np.ndarray]]:
    batches = []
    while True:
        try:
            batches.append(_ready.get_nowait())
        except queue.Empty:
            return batches


def _discard_lux() -> None:
    with _rendered_lock:
        _rendered.clear()
    _take_ready()


@bpy.app.handlers.persistent
def _on_render_end(*_args) -> None:
    """render_complete and render_cancel (the passes of a cancelled render are kept): in the
    render job's thread for F12, so this only queues."""
    with _rendered_lock:
        batch = dict(_rendered)
        _rendered.clear()
    if batch:
        _ready.put(batch)
    if threading.current_thread() is threading.main_thread():
        flush_pending_lux()


def _lux_timer() -> float:
    # Not while a render job runs: it may be evaluating the scene these meshes belong to.
    if not _ready.empty() and not bpy.app.is_job_running("RENDER"):
        flush_pending_lux()
    return LUX_TIMER_INTERVAL


@bpy.app.handlers.persistent
def _on_load_pre(*_args) -> None:
    _discard_lux()  # the results name objects of the file being closed


class FenestraRenderEngine(ViewportMixin, bpy.types.RenderEngine):
    """Final renders here; Rendered shading in the 3D view (view_update, view_draw) in
    engine_viewport.ViewportMixin."""
    bl_idname = "FENESTRA"
    bl_label = "Fenestra"
    bl_use_preview = False  # material previews would need their own light set-up
    bl_use_eevee_viewport = True  # Material Preview shading uses EEVEE
    bl_use_shading_nodes_custom = False  # the standard shader nodes (Principled BSDF) are mapped
    bl_use_postprocess = True

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        for name, channels, chan_id, kind in PASSES:
            self.register_pass(scene, renderlayer, name, channels, chan_id, kind)

    # -- final render ---------------------------------------------------------------------

    def render(self, depsgraph):
        scene = depsgraph.scene
        settings = scene.fenestra
        layer_name = depsgraph.view_layer.name
        self.update_stats("", "Fenestra: exporting the scene")
        try:
            exported = export_depsgraph(depsgraph)
        except (ValueError, RuntimeError, OSError) as error:
            self.report({"ERROR"}, f"Fenestra: {error}")
            return
        for message in exported.warnings:
            self.report({"WARNING"}, f"Fenestra: {message}")
        if self._cancelled_before("the export"):
            return
        self.update_stats("", f"Fenestra: building ({exported.triangle_count} triangles)")
        try:
            session = _core.Session(exported.scene, camera=exported.camera,
                                    sensors=exported.sensors, **session_options(settings))
        except (ValueError, RuntimeError) as error:
            self.report({"ERROR"}, f"Fenestra: {error}")
            return
        if self._cancelled_before("the scene build"):
            return

        region = render_region(scene.render, session.width, session.height)
        result = self.begin_result(0, 0, region[2], region[3], layer=layer_name)
        budget = Budget(settings.time_limit, settings.pass_limit)
        state = {"shown": -1, "start": time.monotonic()}

        def publish():
            stats = session.stats()
            elapsed = time.monotonic() - state["start"]
            self.update_progress(budget.progress(elapsed, stats["passes"]))
            if stats["passes"] == state["shown"]:
                return
            snapshot = session.snapshot()  # the image, its noise and its pass count together
            state["shown"] = snapshot["stats"]["passes"]
            noise = self._write_result(result, snapshot, settings, region)
            self.update_result(result)
            self.update_stats("", format_stats(snapshot["stats"], noise))

        try:  # whatever happens (publish raising), the worker is stopped and the result ended
            outcome = run_progressive(session, budget, self.test_break, publish)
            if outcome.status == "error":
                self.report({"ERROR"}, f"Fenestra: {outcome.error}")
            stats = session.stats()
            for message in stats.get("warnings", []):
                self.report({"WARNING"}, f"Fenestra: {message}")
            if outcome.status == "done" and stats["passes"] == 0:
                self.report({"WARNING"}, f"Fenestra: the Time Limit ran out before a pass of "
                                         f"{settings.rays_per_pass} rays finished: nothing "
                                         f"was rendered (raise the Time Limit or lower Rays "
                                         f"per Pass)")
        finally:
            self.end_result(result)
        if outcome.status == "cancelled":
            print(f"Fenestra: cancelled after {stats['passes']} passes "
                  f"({outcome.cancel_latency:.3f} s to stop)", flush=True)

        if exported.sensors is not None and stats["passes"] > 0:
            lux = session.illuminance()
            with _rendered_lock:
                for group in exported.sensor_groups:
                    _rendered[group.object_name] = lux[group.start:group.start + group.count]
                for name in exported.unstored_grids:
                    _rendered[name] = None

    def _cancelled_before(self, step: str) -> bool:
        """Esc during the export or the scene build (BVH) is seen only once that step ends:
        neither can be interrupted. Then the render ends here, with no result."""
        if not self.test_break():
            return False
        print(f"Fenestra: cancelled during {step}, before the first pass", flush=True)
        return True

    @staticmethod
    def _write_result(result, snapshot: dict, settings, region: tuple[int, int, int, int]) -> float:
        """Copies the render region of a session's snapshot() into the render result (bottom-up
        rows); returns the whole film's relative noise estimate."""
        luminance, error = snapshot["luminance"], snapshot["luminance_error"]
        rgb = snapshot["image"]
        # From the whole film, so that a region is as bright as in the full render.
        exposure = auto_exposure(luminance) if settings.use_auto_exposure else settings.exposure
        x, y, w, h = region
        rows, cols = slice(y, y + h), slice(x, x + w)
        combined = np.empty((h, w, 4), dtype=np.float32)
        combined[..., :3] = rgb[::-1][rows, cols] * np.float32(exposure)
        combined[..., 3] = 1.0
        passes = result.layers[0].passes
        for name, pixels, channels in (("Combined", combined, 4),
                                       ("Luminance", luminance[::-1][rows, cols], 1),
                                       ("Noise", error[::-1][rows, cols], 1)):
            render_pass = passes.find_by_name(name, "")
            if render_pass is not None:
                render_pass.rect.foreach_set(np.ascontiguousarray(pixels).reshape(-1, channels))
        return relative_noise(luminance, error)


def render_region(render, width: int, height: int) -> tuple[int, int, int, int]:
    """The render region (border) in film pixels, bottom-up: (x, y, width, height); the whole
    film without one. Blender's render result covers the region alone, from its corner. The
    light tracer renders the whole view either way: forward rays land anywhere."""
    if not render.use_border:
        return 0, 0, width, height
    x0, x1 = int(render.border_min_x * width), int(render.border_max_x * width)
    y0, y1 = int(render.border_min_y * height), int(render.border_max_y * height)
    return x0, y0, x1 - x0, y1 - y0


def get_panels():
    """Blender's own panels that apply to any engine (output, colour management, camera, mesh
    data, ...), plus the EEVEE material panels that show the node surface."""
    exclude = {"VIEWLAYER_PT_filter", "VIEWLAYER_PT_layer_passes"}
    include = {"EEVEE_MATERIAL_PT_context_material", "EEVEE_MATERIAL_PT_surface",
               "EEVEE_MATERIAL_PT_settings", "DATA_PT_EEVEE_light", "DATA_PT_light"}
    panels = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if engines is None or panel.__name__ in exclude:
            continue
        if "BLENDER_RENDER" in engines or panel.__name__ in include:
            panels.append(panel)
    return panels


def _handlers() -> list:
    h = bpy.app.handlers
    return [(h.render_complete, _on_render_end), (h.render_cancel, _on_render_end),
            (h.load_pre, _on_load_pre)]


def register() -> None:
    bpy.utils.register_class(FenestraRenderEngine)
    for panel in get_panels():
        panel.COMPAT_ENGINES.add("FENESTRA")
    for handlers, handler in _handlers():
        if handler not in handlers:
            handlers.append(handler)
    if not bpy.app.timers.is_registered(_lux_timer):
        bpy.app.timers.register(_lux_timer, first_interval=LUX_TIMER_INTERVAL, persistent=True)


def unregister() -> None:
    if bpy.app.timers.is_registered(_lux_timer):
        bpy.app.timers.unregister(_lux_timer)
    for handlers, handler in _handlers():
        if handler in handlers:
            handlers.remove(handler)
    _discard_lux()
    for panel in get_panels():
        panel.COMPAT_ENGINES.discard("FENESTRA")
    bpy.utils.unregister_class(FenestraRenderEngine)

"""Runs inside Blender with a window (under Xvfb), started by test_viewport_gui.py:

    blender --factory-startup --addons fenestra FILE.blend --python viewport_driver.py -- OUT_DIR

Maximises the 3D view, looks from inside the room at the south wall with its tagged window,
switches to Rendered shading (engine FENESTRA), and takes two window screenshots: an early one
once the viewport render has a few passes, a late one when it has finished several times as
many (the viewport pass limit, set after the early shot, ends it there). Then switches the
display to Ray Entries (with the Standard view transform, under which it shows its colours
exactly, and the Fenestra overlays hidden, so all of it can be compared) and takes a third once
the heat map is drawn: of the same, finished pass, so the shot and the saved map are one image.
After leaving Rendered shading (the render thread must end), a fourth in Solid shading with the
window object in Edit Mode (the tag overlay drawn from the edit mesh). Writes OUT_DIR/early.png,
OUT_DIR/late.png, OUT_DIR/entries.png, OUT_DIR/edit.png, OUT_DIR/entries_map.npy (the heat
map's sRGB colours per film pixel) and OUT_DIR/info.json (the passes at each shot, the 3D
view's region in window pixels, the window pane's corners projected into it, the header texts,
whether the switch kept the session, the film's rectangle in the region, the serials of the
pass drawn and of the map saved, the mode of the last shot), then quits. Any failure writes
info.json with "error" and exits 1.
"""
import json
import os
import pathlib
import sys
import time
import traceback

import bpy
from bpy_extras.view3d_utils import location_3d_to_region_2d
from mathutils import Matrix, Vector

OUT = pathlib.Path(sys.argv[sys.argv.index("--") + 1])
EARLY_PASSES, LATE_FACTOR, TIMEOUT = 4, 6, 90.0
WINDOW_PANE = [(1.0, 0.0, 0.75), (3.0, 0.0, 0.75), (3.0, 0.0, 2.25), (1.0, 0.0, 2.25)]

start = time.monotonic()
info = {"shots": {}}


def finish(code):
    (OUT / "info.json").write_text(json.dumps(info, indent=2))
    sys.stdout.flush()
    os._exit(code)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = max((a for a in window.screen.areas if a.type == "VIEW_3D"),
               key=lambda a: a.width * a.height)
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def setup():
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screen_full_area()
    return None


def configure():
    window, area, region = view3d()
    space = area.spaces.active
    space.overlay.show_floor = False
    space.overlay.show_axis_x = space.overlay.show_axis_y = False
    space.show_gizmo = False
    space.lens = 22.0
    rv3d = space.region_3d
    rv3d.view_perspective = "PERSP"
    # eye at (2, 3.6, 1.5) looking south (-y), +z up
    rv3d.view_rotation = Matrix(((-1, 0, 0), (0, 0, 1), (0, 1, 0))).to_quaternion()
    rv3d.view_distance = 3.0
    rv3d.view_location = (2.0, 0.6, 1.5)
    space.shading.type = "RENDERED"
    return None


def renders():
    from fenestra import engine_viewport
    return list(engine_viewport._renders)


def passes():
    rs = renders()
    if not rs:
        return 0
    snap = rs[0].snapshot()
    return 0 if snap is None else snap.stats["passes"]


def shoot(name):
    window, area, region = view3d()
    path = OUT / f"{name}.png"
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=str(path))
    rv3d = area.spaces.active.region_3d
    corners = [location_3d_to_region_2d(region, rv3d, Vector(p)) for p in WINDOW_PANE]
    info["shots"][name] = {
        "passes": passes(), "seconds": time.monotonic() - start,
        "state": renders()[0].state if renders() else None,
        "window": [window.width, window.height],
        "region": [region.x, region.y, region.width, region.height],
        "pane": [list(c) if c is not None else None for c in corners],
    }
    print(f"viewport_driver: {name}: {info['shots'][name]}", flush=True)


def edit_window_pane():
    """Solid shading, the window object in Edit Mode with nothing selected (the selection's
    own tint would cover the pane), the tag overlay on: the tint of the edit mesh's tags."""
    window, area, region = view3d()
    pane = bpy.data.objects["window"]
    bpy.context.view_layer.objects.active = pane
    pane.select_set(True)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_mode(type="FACE")
        bpy.ops.mesh.select_all(action="DESELECT")
    bpy.context.window_manager.fenestra_show_tags = True


state = {"step": "setup"}


def tick():
    try:
        elapsed = time.monotonic() - start
        if elapsed > TIMEOUT:
            info["error"] = f"timed out in step {state['step']} ({passes()} passes)"
            finish(1)
        step = state["step"]
        if step == "setup":
            setup()
            state["step"] = "configure"
        elif step == "configure":
            configure()
            state["step"] = "early"
        elif step == "early":
            rs = renders()
            if rs and rs[0].state == "error":
                info["error"] = f"viewport render failed: {rs[0].error}"
                finish(1)
            if passes() >= EARLY_PASSES:
                time.sleep(0.3)  # let the redraw of this pass land
                state["early_passes"] = passes()
                state["step"] = "draw_early"
        elif step == "draw_early":
            shoot("early")
            # display only (no restart): the render ends at this many passes
            bpy.context.scene.fenestra.viewport_pass_limit = \
                LATE_FACTOR * max(1, info["shots"]["early"]["passes"])
            state["step"] = "late"
        elif step == "late":
            rs = renders()
            if rs and rs[0].state == "done" and rs[0].drawn_serial == rs[0].serial:
                time.sleep(0.3)  # let the redraw of the last pass land
                state["step"] = "draw_late"
        elif step == "draw_late":
            shoot("late")
            rs = renders()
            info["status_text"] = rs[0].status_text if rs else None
            # display only: the same session must go on
            state["session"] = rs[0]._session
            bpy.context.scene.view_settings.view_transform = "Standard"
            wm = bpy.context.window_manager
            wm.fenestra_show_tags = wm.fenestra_show_lux = False
            bpy.context.scene.fenestra.viewport_display = "RAY_ENTRIES"
            state["step"] = "entries"
        elif step == "entries":
            rs = renders()
            if rs and "ray entries" in rs[0].status_text:
                time.sleep(0.3)  # let the redraw land
                state["step"] = "draw_entries"
        elif step == "draw_entries":
            shoot("entries")
            rs = renders()
            info["entries_status_text"] = rs[0].status_text
            info["same_session"] = rs[0]._session is state["session"]
            # the heat map of the pass drawn (the render is done: no pass since), and where
            import numpy as np
            from fenestra.entry_map import entry_map
            snapshot = rs[0].snapshot()
            np.save(OUT / "entries_map.npy", entry_map(snapshot.entries).rgb)
            info["entries_rect"] = list(snapshot.frame.rect)
            info["entries_serials"] = {"drawn": rs[0].drawn_serial, "saved": snapshot.serial,
                                       "state": rs[0].state}
            # tear down: leave Rendered shading; the render must stop
            _w, area, _r = view3d()
            area.spaces.active.shading.type = "SOLID"
            state["step"] = "teardown"
            state["teardown_at"] = time.monotonic()
        elif step == "teardown":
            import threading
            workers = [t.name for t in threading.enumerate() if t.name.startswith("fenestra")]
            if not workers and not renders():
                info["teardown_seconds"] = time.monotonic() - state["teardown_at"]
                edit_window_pane()
                state["step"] = "edit_wait"
            if time.monotonic() - state["teardown_at"] > 5:
                info["error"] = f"viewport render still running after teardown: {workers}"
                finish(1)
        elif step == "edit_wait":  # one more tick: the redraw in Edit Mode lands
            state["step"] = "draw_edit"
        elif step == "draw_edit":
            shoot("edit")
            info["edit_mode"] = bpy.context.mode
            finish(0)
    except Exception:
        info["error"] = traceback.format_exc()
        finish(1)
    return 0.1


bpy.app.timers.register(tick, first_interval=0.5)

"""Rendered shading in Blender's real window, under Xvfb (software OpenGL): a small daylit room
with a tagged window, seen from inside toward the window. Four screenshots (kept in
tests/artifacts/gui/): an early one after a few passes, a late one when the render has finished
six times as many, one after switching the display to Ray Entries, and one in Solid shading
with the window in Edit Mode. Checks: the render is not blank, the tag overlay tints the
window pane blue (over the render, and from the edit mesh in Edit Mode), the late image is
less noisy than the early one, the switch keeps the session and draws the heat map in its own
colours, and leaving Rendered shading stops the render thread.

Runs in the headless suite (it starts its own Blender under xvfb-run); skipped when xvfb-run is
missing. Alone: tests/blender/run_gui.sh."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import scenes
from conftest import ROOT, blender_binary
from test_progressive import HEADER

pytestmark = [pytest.mark.blender,
              pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run")]

HERE = ROOT / "tests" / "blender" / "gui"
ARTIFACTS = ROOT / "tests" / "artifacts" / "gui"


def make_blend(path):
    """The daylit room of scenes.py, set up for a quick viewport, with a sensor result."""
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = scenes.build_blender(passes=2, rays_per_pass=1 << 14, threads=0)
    bpy.ops.render.render()  # fills the sensor grid's fenestra_lux (main thread: at once)
    s = scene.fenestra
    s.emission = "portal"  # the tagged window
    s.viewport_pixel_size = "4"
    s.viewport_pass_limit = 0
    s.rays_per_pass = 1 << 15
    bpy.ops.wm.save_as_mainfile(filepath=str(path), compress=True)


def load_png(path):
    """(H, W, 3) float in 0..1, row 0 at the bottom (window coordinates)."""
    import bpy
    image = bpy.data.images.load(str(path))
    try:
        w, h = image.size
        pixels = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return pixels.reshape(h, w, 4)[..., :3]


def box(region, fx0, fy0, fx1, fy1):
    """Slices of a sub-rectangle of the region, in fractions of its size."""
    x, y, w, h = region
    return (slice(int(y + fy0 * h), int(y + fy1 * h)), slice(int(x + fx0 * w), int(x + fx1 * w)))


def high_frequency(luma):
    """Mean absolute difference from the 3 x 3 box mean, over the mean: relative pixel noise."""
    pad = np.pad(luma, 1, mode="edge")
    blur = sum(pad[1 + dy:1 + dy + luma.shape[0], 1 + dx:1 + dx + luma.shape[1]]
               for dy in (-1, 0, 1) for dx in (-1, 0, 1)) / 9.0
    return float(np.abs(luma - blur).mean() / max(luma.mean(), 1e-6))


def test_rendered_viewport_under_xvfb(addon, user_scripts):
    if ARTIFACTS.exists():
        shutil.rmtree(ARTIFACTS)
    ARTIFACTS.mkdir(parents=True)
    blend = ARTIFACTS / "daylit_room.blend"
    make_blend(blend)
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(user_scripts))
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", blender_binary(),
           "--factory-startup", "--addons", "fenestra", str(blend),
           "--python", str(HERE / "viewport_driver.py"), "--", str(ARTIFACTS)]
    run = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=150)
    (ARTIFACTS / "blender.log").write_text(run.stdout + "\n--- stderr ---\n" + run.stderr)
    info_path = ARTIFACTS / "info.json"
    assert info_path.exists(), f"the driver wrote nothing; see {ARTIFACTS / 'blender.log'}"
    info = json.loads(info_path.read_text())
    assert "error" not in info, info.get("error")
    assert run.returncode == 0, run.stderr[-2000:]
    assert "Traceback" not in run.stderr, run.stderr[-2000:]

    early, late = info["shots"]["early"], info["shots"]["late"]
    assert late["passes"] >= 4 * early["passes"] > 0
    assert HEADER.match(info["status_text"]), info["status_text"]  # pass, rays/s, noise, useful
    assert info["teardown_seconds"] < 2.0

    images = {name: load_png(ARTIFACTS / f"{name}.png") for name in ("early", "late")}
    region = early["region"]
    assert early["region"] == late["region"]
    pane = np.array(early["pane"], dtype=np.float64)  # region coordinates of the pane corners
    px0, py0 = pane.min(axis=0) + region[:2]
    px1, py1 = pane.max(axis=0) + region[:2]
    mx, my = 0.15 * (px1 - px0), 0.15 * (py1 - py0)
    pane_slice = (slice(int(py0 + my), int(py1 - my)), slice(int(px0 + mx), int(px1 - mx)))
    # the south wall left of the window, between the sill and the head
    wall_x0 = (px0 - region[0]) / region[2] - 0.12
    wall_slice = box(region, wall_x0, (py0 - region[1] + my) / region[3], wall_x0 + 0.08,
                     (py1 - region[1] - my) / region[3])

    for name, image in images.items():
        render = image[box(region, 0.05, 0.15, 0.95, 0.85)]
        assert render.std() > 0.03, f"{name}: the viewport looks blank"
        background = np.array([0.224, 0.224, 0.224])  # Blender's default viewport grey
        assert np.abs(render.mean(axis=(0, 1)) - background).max() > 0.02 or render.std() > 0.1
        assert_window_tint(name, image, pane_slice, wall_slice)

    luma = {name: image[wall_slice] @ np.array([0.2126, 0.7152, 0.0722])
            for name, image in images.items()}
    noise = {name: high_frequency(v) for name, v in luma.items()}
    info["noise"] = noise
    info_path.write_text(json.dumps(info, indent=2))
    assert luma["late"].mean() > 0.01, "the wall is black"
    assert noise["late"] < 0.8 * noise["early"], noise
    check_entries_shot(info, region)
    # Solid shading, the window in Edit Mode: the tint comes from the edit mesh's tags
    assert info["edit_mode"] == "EDIT_MESH" and info["shots"]["edit"]["region"] == region
    assert_window_tint("edit", load_png(ARTIFACTS / "edit.png"), pane_slice, wall_slice)


def assert_window_tint(name, image, pane_slice, wall_slice):
    """The tag overlay's blue on the window pane, not on the wall beside it."""
    inside = image[pane_slice].reshape(-1, 3).mean(axis=0)
    wall = image[wall_slice].reshape(-1, 3).mean(axis=0)
    blue_inside, blue_wall = inside[2] - inside[0], wall[2] - wall[0]
    assert blue_inside > 0.15 and blue_inside > blue_wall + 0.15, \
        f"{name}: no window tint (pane {inside}, wall {wall})"


def check_entries_shot(info, region):
    """The Ray Entries display: drawn without restarting the render, and showing the heat map
    the driver saved in its own colours, under the Standard view transform. The render had
    finished (the viewport pass limit), so the map drawn and the map saved are of one pass:
    the 99th-percentile scale cannot move between them. Compared in blocks of 8 x 8 film
    pixels (32 x 32 screen pixels) away from the header text and the camera's outline, so that
    neither texture filtering nor the noise between neighbouring pixels counts. The room has both ends of the scale: the sun patch
    and the south wall, where daylight, which comes in going north, never lands first."""
    shot = info["shots"]["entries"]
    assert info["same_session"]
    assert shot["passes"] == info["shots"]["late"]["passes"]  # the same session, done
    serials = info["entries_serials"]
    assert serials["state"] == "done" and serials["drawn"] == serials["saved"], serials
    assert "ray entries:" in info["entries_status_text"]
    assert "% of rays land in view" in info["entries_status_text"]
    image = load_png(ARTIFACTS / "entries.png")  # row 0 at the bottom
    heat = np.load(ARTIFACTS / "entries_map.npy")  # (H, W, 3) sRGB, row 0 at the top
    h, w, _ = heat.shape
    x0, y0, x1, y1 = info["entries_rect"]  # the film in region pixels, origin bottom-left
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    rx, ry, rw, rh = region
    b = 8
    shown, expected = [], []
    for by in range(h // b):
        top, bottom = ry + y1 - by * b * sy, ry + y1 - (by + 1) * b * sy  # window rows
        if bottom < ry + 0.05 * rh or top > ry + 0.8 * rh:
            continue
        for bx in range(w // b):
            left, right = rx + x0 + bx * b * sx, rx + x0 + (bx + 1) * b * sx
            if left < rx + 0.02 * rw or right > rx + 0.98 * rw:
                continue
            block = image[int(np.ceil(bottom)):int(top), int(np.ceil(left)):int(right)]
            shown.append(block.reshape(-1, 3).mean(axis=0))
            expected.append(heat[by * b:(by + 1) * b, bx * b:(bx + 1) * b].reshape(-1, 3)
                            .mean(axis=0))
    shown, expected = np.array(shown), np.array(expected)
    assert len(shown) > 300
    luma = expected @ np.array([0.2126, 0.7152, 0.0722])
    assert luma.min() < 0.1 and luma.max() > 0.5  # both ends of the scale are in view
    # Most blocks match to the 8-bit rounding (Filmic would lift the dark end by 0.03-0.04);
    # a few are crossed by the camera's outline or the 3D cursor.
    off = np.abs(shown - expected).max(axis=1)
    assert np.median(off) < 0.002 and np.mean(off < 0.01) > 0.9, \
        f"median {np.median(off):.4f}, blocks off by > 0.01: {np.mean(off >= 0.01):.3f}"

"""`blender -b file.blend --addons fenestra -E FENESTRA -f 1` on a small generated .blend: the
multilayer EXR holds the absolute Luminance (cd/m²) and Noise passes, rows top-down as in the
Python API, and the Combined pass is RGB times the exposure."""
import numpy as np
import pytest

import fenestra as fx
import scenes
from conftest import run_blender
from exr import read_exr
from fenestra.progressive import auto_exposure
from test_progressive import HEADER

pytestmark = pytest.mark.blender

PASSES, SEED, THREADS, RAYS = 6, 5, 2, 1 << 14


def make_blend(directory, exposure=None, passes=PASSES, time_limit=0.0, border=None,
               crop=False, rays=RAYS):
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = scenes.build_blender(bpy.context.scene, passes=passes, rays_per_pass=rays,
                                 threads=THREADS, seed=SEED)
    scene.fenestra.time_limit = time_limit
    if border is not None:
        render = scene.render
        render.use_border, render.use_crop_to_border = True, crop
        (render.border_min_x, render.border_max_x), (render.border_min_y,
                                                     render.border_max_y) = border
    if exposure is not None:
        scene.fenestra.use_auto_exposure = False
        scene.fenestra.exposure = exposure
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.exr_codec = "NONE"
    settings.color_depth = "32"
    scene.render.filepath = str(directory / "frame_")
    path = directory / "room.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)
    return path


def test_final_render_exr_is_absolute(addon, tmp_path, user_scripts):
    blend = make_blend(tmp_path, exposure=0.25)
    run = run_blender(["-b", str(blend), "--addons", "fenestra", "-E", "FENESTRA", "-f", "1"],
                      user_scripts)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Traceback" not in run.stderr, run.stderr
    exr = tmp_path / "frame_0001.exr"
    assert exr.exists(), run.stdout
    channels = read_exr(exr)
    assert "ViewLayer.Luminance.X" in channels and "ViewLayer.Noise.X" in channels, list(channels)
    lum = channels["ViewLayer.Luminance.X"]
    noise = channels["ViewLayer.Noise.X"]
    rgb = np.dstack([channels[f"ViewLayer.Combined.{c}"] for c in "RGB"])
    assert lum.shape == (scenes.HEIGHT, scenes.WIDTH)

    # The same scene through the Python API, same seed and threads: the same numbers.
    direct, camera, sensors = scenes.build_fx()
    session = fx.Session(direct, camera=camera, sensors=sensors, seed=SEED, threads=THREADS,
                         rays_per_pass=RAYS, emission=scenes.EMISSION)
    session.run(passes=PASSES)
    np.testing.assert_allclose(lum, session.luminance(), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(noise, session.luminance_error(), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(rgb, session.image() * 0.25, rtol=1e-6, atol=1e-6)

    # And an independent render (another seed) agrees within the estimated error: absolute.
    other = fx.Session(direct, camera=camera, sensors=sensors, seed=SEED + 100,
                       threads=THREADS, rays_per_pass=RAYS, emission=scenes.EMISSION)
    other.run(passes=PASSES)
    mean_a, mean_b = float(lum.mean()), float(other.luminance().mean())
    sigma = np.sqrt((noise.astype(float) ** 2).sum() + (other.luminance_error() ** 2).sum()) \
        / lum.size
    assert abs(mean_a - mean_b) < 5 * sigma + 1e-3 * mean_b, (mean_a, mean_b, sigma)
    assert 1.0 < mean_a < 1e5  # cd/m², not a display value

    # The top of the image is north (the camera looks down with +y up): rows are not flipped.

    # The header line (update_stats): pass, rays/s, noise, useful fraction of the last pass.
    passes = [int(m[1]) for m in HEADER.finditer(run.stdout)]
    assert passes and passes[-1] == PASSES, run.stdout


@pytest.mark.parametrize("crop", [True, False])
def test_a_render_region_is_that_part_of_the_full_render(addon, tmp_path, user_scripts, crop):
    """A render region (border): the frame holds that part of the film, exposed as the whole,
    cropped to it or in its place in the full frame. The bounds are not whole pixels."""
    blend = make_blend(tmp_path, exposure=0.25, border=((0.2, 0.71), (0.13, 0.5)), crop=crop)
    run = run_blender(["-b", str(blend), "--addons", "fenestra", "-E", "FENESTRA", "-f", "1"],
                      user_scripts)
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stdout + run.stderr
    channels = read_exr(tmp_path / "frame_0001.exr")
    lum = channels["ViewLayer.Luminance.X"]
    rgb = np.dstack([channels[f"ViewLayer.Combined.{c}"] for c in "RGB"])

    direct, camera, sensors = scenes.build_fx()
    session = fx.Session(direct, camera=camera, sensors=sensors, seed=SEED, threads=THREADS,
                         rays_per_pass=RAYS, emission=scenes.EMISSION)
    session.run(passes=PASSES)
    # Pixels 12-45 of 64 across, 6-24 of 48 up from the bottom: rows 24-42 from the top.
    x0, x1, top, bottom = 12, 45, scenes.HEIGHT - 24, scenes.HEIGHT - 6
    part = np.s_[top:bottom, x0:x1]
    expected_lum, expected_rgb = session.luminance()[part], session.image()[part] * 0.25
    if crop:
        assert lum.shape == (bottom - top, x1 - x0)
    else:
        assert lum.shape == (scenes.HEIGHT, scenes.WIDTH)
        lum, rgb = lum[part], rgb[part]
    np.testing.assert_allclose(lum, expected_lum, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(rgb, expected_rgb, rtol=1e-6, atol=1e-6)


def test_a_time_limit_shorter_than_a_pass_warns_that_nothing_was_rendered(addon, tmp_path,
                                                                           user_scripts):
    blend = make_blend(tmp_path, passes=0, time_limit=0.2, rays=1 << 25)
    run = run_blender(["-b", str(blend), "--addons", "fenestra", "-E", "FENESTRA", "-f", "1"],
                      user_scripts)
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stdout + run.stderr
    assert "Time Limit ran out before a pass of 33554432 rays finished" in run.stdout + run.stderr


def test_auto_exposure(addon, tmp_path, user_scripts):
    blend = make_blend(tmp_path, passes=2)
    run = run_blender(["-b", str(blend), "--addons", "fenestra", "-E", "FENESTRA", "-f", "1"],
                      user_scripts)
    assert run.returncode == 0, run.stdout + run.stderr
    channels = read_exr(tmp_path / "frame_0001.exr")
    y = 0.2126 * channels["ViewLayer.Combined.R"] + 0.7152 * channels["ViewLayer.Combined.G"] \
        + 0.0722 * channels["ViewLayer.Combined.B"]
    lum = channels["ViewLayer.Luminance.X"]
    k = auto_exposure(lum)
    np.testing.assert_allclose(y, lum * k, rtol=1e-4, atol=1e-7)
    assert abs(auto_exposure(y) - 1.0) < 1e-3  # the exposed image has its key at 0.18


def test_auto_exposure_of_sparse_images():
    rng = np.random.default_rng(1)
    converged = np.full((240, 320), 100.0)
    # an early light-tracing image: 1 pixel in 100 hit, with 100 times the value (same mean)
    sparse = np.where(rng.random((240, 320)) < 0.01, 10000.0, 0.0)
    assert abs(auto_exposure(converged) - 0.0018) < 1e-9
    # per pixel, the positive values alone would give 1.8e-5: 100 times too dark
    assert 0.2 < auto_exposure(sparse) / auto_exposure(converged) < 5
    assert auto_exposure(np.zeros((10, 10))) == 1.0

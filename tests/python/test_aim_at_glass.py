"""Bounces outside aimed at the glass panes (`aim_at_glass=True`, the default, for emission
that marks no portals): unbiased, and far less noisy where the light enters after a bounce
outside.

The scene is the daylit room (one glazed south window, a 16 m ground of ρ 0.2) with the sun in
the north and no sky: no light enters directly, all of it has bounced off the sunlit ground or
the room's outside first, and a cosine bounce off the ground finds the window rarely.
Agreement is |a - b| <= 4 hypot(σa, σb) at every sensor and on the region mean, with each σ
asserted small enough to make that meaningful; the two sides use different seeds. Pass
counts, not seconds: the numbers depend only on the seeds and the thread count.
"""
import pathlib
import sys

import numpy as np
import pytest

import fenestra as fx
from fenestra.geometry import rectangle

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes" / "daylit_room"))
from make_daylit_room import build  # noqa: E402

RAYS_PER_PASS = 1 << 16
MAX_REL_SIGMA = 0.05


def ground_lit_room() -> fx.Scene:
    scene = build()
    scene.sky = None
    scene.sun = fx.Sun(35.0, 0.0, 70000.0)
    return scene


def render(emission: str, aim: bool, seed: int, passes: int) -> dict:
    scene = ground_lit_room()
    s = fx.Session(scene, emission=emission, seed=seed, rays_per_pass=RAYS_PER_PASS,
                   aim_at_glass=aim)
    assert s.run(passes=passes)
    x0, y0, x1, y1 = scene.region
    lum = s.luminance()[y0:y1, x0:x1].astype(np.float64)
    err = s.luminance_error()[y0:y1, x0:x1].astype(np.float64)
    return dict(E=np.asarray(s.illuminance(), dtype=np.float64),
                sE=np.asarray(s.illuminance_error(), dtype=np.float64),
                region=lum.mean(), region_sigma=np.sqrt((err ** 2).sum()) / err.size,
                state=s.stats()["emission_state"])


@pytest.fixture(scope="module")
def unaimed():
    return render("uniform", False, 11, 400)


@pytest.mark.parametrize("emission", ["uniform", "adaptive"])
def test_aimed_bounces_agree_with_cosine_bounces(unaimed, emission):
    aimed = render(emission, True, 22, 120)
    assert aimed["state"]["glass_triangles_aimed_at"] == 2
    for r in (aimed, unaimed):
        assert np.all(r["sE"] <= MAX_REL_SIGMA * r["E"]), r["sE"] / r["E"]
        assert r["region_sigma"] <= MAX_REL_SIGMA * r["region"]
    tol = 4 * np.hypot(aimed["sE"], unaimed["sE"])
    assert np.all(np.abs(aimed["E"] - unaimed["E"]) <= tol), (aimed["E"], unaimed["E"], tol)
    assert abs(aimed["region"] - unaimed["region"]) <= 4 * np.hypot(
        aimed["region_sigma"], unaimed["region_sigma"])


def test_aimed_bounces_lower_the_error_at_equal_rays(unaimed):
    """The same emitted rays give a far smaller variance at every sensor and on the region
    (measured: 14-22x at the sensors, 7x on the region)."""
    aimed = render("uniform", True, 33, 400)
    ratio = (unaimed["sE"] / unaimed["E"]) ** 2 / (aimed["sE"] / aimed["E"]) ** 2
    assert np.all(ratio >= 4), ratio
    assert (unaimed["region_sigma"] / aimed["region_sigma"]) ** 2 >= 3


def test_only_emission_without_portals_aims_at_glass():
    """`portal` aims at its own portals; turned off, or with no glass, nothing is aimed at."""
    scene = ground_lit_room()

    def state(scene, **kwargs):
        s = fx.Session(scene, rays_per_pass=1 << 12, **kwargs)
        return s.stats()["emission_state"]

    assert "glass_triangles_aimed_at" in state(scene)
    assert "glass_triangles_aimed_at" not in state(scene, aim_at_glass=False)
    assert "glass_triangles_aimed_at" not in state(scene, emission="portal")
    bare = fx.Scene()
    bare.add_mesh(*rectangle((0, 0, 0), (4, 0, 0), (0, 4, 0)), material=fx.Diffuse(0.5))
    bare.sun = scene.sun
    bare.camera = scene.camera
    assert "glass_triangles_aimed_at" not in state(bare)

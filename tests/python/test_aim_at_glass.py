"""The glass panes standing in for portals (`aim_at_glass=True`, the default): bounces outside
aimed at them where the emission marks no portals, and the portal strategies emitting through
them where no face is tagged. Unbiased, and far less noisy.

The bounces: the daylit room (one glazed south window, a 16 m ground of ρ 0.2) with the sun in
the north and no sky: no light enters directly, all of it has bounced off the sunlit ground or
the room's outside first, and a cosine bounce off the ground finds the window rarely. The
emission: the same room untagged, under its own sky and sun.
Agreement is |a - b| <= 4 hypot(σa, σb) at every sensor and on the region mean, with each σ
asserted small enough to make that meaningful (≤ 3%); the two sides use different seeds. Pass
counts, not seconds: the numbers depend only on the seeds and the thread count.
"""
import pathlib
import sys

import numpy as np
import pytest

import fenestra as fx
from fenestra.geometry import icosphere, rectangle

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes" / "daylit_room"))
from make_daylit_room import build  # noqa: E402

RAYS_PER_PASS = 1 << 16
UNAIMED_PASSES, AIMED_PASSES = 1200, 400
MAX_REL_SIGMA = 0.03


def ground_lit_room(tagged: bool = True) -> fx.Scene:
    scene = build(tagged)
    scene.sky = None
    scene.sun = fx.Sun(35.0, 0.0, 70000.0)
    return scene


def render(emission: str, aim: bool, seed: int, passes: int, guiding: bool = False,
           scene: fx.Scene | None = None) -> dict:
    if scene is None:
        scene = ground_lit_room()
    s = fx.Session(scene, emission=emission, seed=seed, rays_per_pass=RAYS_PER_PASS,
                   aim_at_glass=aim, guiding=guiding)
    assert s.run(passes=passes)
    x0, y0, x1, y1 = scene.region
    lum = s.luminance()[y0:y1, x0:x1].astype(np.float64)
    err = s.luminance_error()[y0:y1, x0:x1].astype(np.float64)
    return dict(E=np.asarray(s.illuminance(), dtype=np.float64),
                sE=np.asarray(s.illuminance_error(), dtype=np.float64),
                region=lum.mean(), region_sigma=np.sqrt((err ** 2).sum()) / err.size,
                state=s.stats()["emission_state"], warnings=s.stats()["warnings"],
                passes=passes)


@pytest.fixture(scope="module")
def unaimed():
    return render("uniform", False, 11, UNAIMED_PASSES)


@pytest.mark.parametrize("emission, guiding, tagged",
                         [("uniform", False, True), ("adaptive", False, True),
                          ("adaptive", True, True), ("portal+adaptive", False, False)])
def test_aimed_bounces_agree_with_cosine_bounces(unaimed, emission, guiding, tagged):
    """Untagged, `portal+adaptive` emits through the pane too, though no light reaches it
    straight from the sun: its adaptive share and the aimed bounces carry all of it."""
    aimed = render(emission, True, 22, AIMED_PASSES, guiding, scene=ground_lit_room(tagged))
    assert aimed["state"]["glass_triangles_aimed_at"] == 2
    assert_agree(aimed, unaimed)


def assert_agree(a: dict, b: dict) -> None:
    for r in (a, b):
        assert np.all(r["sE"] <= MAX_REL_SIGMA * r["E"]), r["sE"] / r["E"]
        assert r["region_sigma"] <= MAX_REL_SIGMA * r["region"]
    tol = 4 * np.hypot(a["sE"], b["sE"])
    assert np.all(np.abs(a["E"] - b["E"]) <= tol), (a["E"], b["E"], tol)
    assert abs(a["region"] - b["region"]) <= 4 * np.hypot(a["region_sigma"], b["region_sigma"])


def per_ray(r: dict, sigma: str, value: str):
    """Relative variance times the rays that made it."""
    return (r[sigma] / r[value]) ** 2 * r["passes"]


def test_aimed_bounces_lower_the_error_at_equal_rays(unaimed):
    """The same emitted rays give a far smaller variance at the sensors and on the region
    (measured: 3.6-12x at the sensors, 9.1x on their mean; 5.8x on the region). The unaimed
    variance is heavy-tailed (ground light found by rare cosine bounces), so a sensor's
    ratio is itself uncertain: the bound is on their mean, each sensor's above 2."""
    aimed = render("uniform", True, 33, AIMED_PASSES)
    ratio = per_ray(unaimed, "sE", "E") / per_ray(aimed, "sE", "E")
    assert ratio.mean() >= 4 and np.all(ratio >= 2), ratio
    assert per_ray(unaimed, "region_sigma", "region") >= 3 * per_ray(aimed, "region_sigma",
                                                                       "region")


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


def add_vase(scene) -> None:
    """A glass vase of 1280 triangles: more glass than stands in for portals."""
    scene.add_mesh(*icosphere((2.5, 2.0, 0.5), 0.2, 3), material=fx.Glass(1.52, 0.96),
                   name="vase")


def test_glass_of_too_many_triangles_is_not_aimed_at_and_says_so():
    """Each aimed bounce weighs every pane: a glass vase of 1280 triangles is not aimed at."""
    scene = ground_lit_room()
    add_vase(scene)
    s = fx.Session(scene, rays_per_pass=1 << 12)
    assert "glass_triangles_aimed_at" not in s.stats()["emission_state"]
    assert any("more than 256 triangles" in w for w in s.stats()["warnings"])
    assert not any("aim_at_glass" in w
                   for w in fx.Session(scene, aim_at_glass=False).stats()["warnings"])


@pytest.mark.parametrize("emission", ["portal", "portal+adaptive"])
def test_glass_of_too_many_triangles_does_not_stand_in_for_portals(emission):
    """Untagged, with the vase: `portal` is `uniform` and `portal+adaptive` is `adaptive`, and
    both the strategy's and the glass's warnings say why."""
    scene = build(tagged=False)
    add_vase(scene)
    st = fx.Session(scene, emission=emission, rays_per_pass=1 << 12).stats()
    assert "glass_triangles_aimed_at" not in st["emission_state"]
    assert any("more than 256 triangles" in w and "tag the windows" in w
               for w in st["warnings"]), st["warnings"]
    assert any("no portal faces" in w for w in st["warnings"]), st["warnings"]


def test_glass_of_too_many_triangles_on_a_tagged_scene_points_to_the_portal_strategies():
    """Tagged, `uniform` aims at no tag: the advice is a portal strategy, not tagging."""
    scene = build(tagged=True)
    add_vase(scene)
    warnings = fx.Session(scene, rays_per_pass=1 << 12).stats()["warnings"]
    glass = [w for w in warnings if "more than 256 triangles" in w]
    assert glass and "'portal' or 'portal+adaptive'" in glass[0], warnings
    assert "tag the windows" not in glass[0]
    portal = fx.Session(scene, emission="portal", rays_per_pass=1 << 12)
    assert not any("aim_at_glass" in w for w in portal.stats()["warnings"])


# The glass standing in for the portal faces of an untagged scene: the portal strategies emit
# through the panes.
UNTAGGED_UNIFORM_PASSES, UNTAGGED_PORTAL_PASSES = 400, 50


@pytest.fixture(scope="module")
def untagged_uniform():
    """Nothing stands in for portals: emission and bounces as if there were no glass."""
    return render("uniform", False, 44, UNTAGGED_UNIFORM_PASSES, scene=build(tagged=False))


@pytest.mark.parametrize("emission", ["portal", "portal+adaptive"])
def test_portal_emission_through_the_glass_agrees_with_uniform(untagged_uniform, emission):
    """Unbiased, and the emission goes through the panes: per emitted ray, the variance is far
    lower than `uniform`'s (measured 11x and 16x at the sensors' mean, 42x and 68x on the
    region; the bounds are margins below those, not derived from an error estimate)."""
    r = render(emission, True, 55, UNTAGGED_PORTAL_PASSES, scene=build(tagged=False))
    assert r["state"]["glass_triangles_aimed_at"] == 2
    # How an untagged scene renders under the CLI's and add-on's default: no warning, and no
    # fallback.
    assert not r["warnings"], r["warnings"]
    assert_agree(r, untagged_uniform)
    assert (per_ray(untagged_uniform, "sE", "E") / per_ray(r, "sE", "E")).mean() >= 4
    assert per_ray(untagged_uniform, "region_sigma", "region") >= 10 * per_ray(
        r, "region_sigma", "region")


@pytest.mark.parametrize("emission", ["portal", "portal+adaptive"])
def test_glass_stands_in_only_where_no_face_is_tagged(emission):
    """Tagged faces are the portals; with aim_at_glass off nothing stands in (`portal` is
    then `uniform`, `portal+adaptive` is `adaptive`)."""
    def stats(scene, **kwargs):
        return fx.Session(scene, emission=emission, rays_per_pass=1 << 12, **kwargs).stats()

    tagged = stats(build())
    assert "glass_triangles_aimed_at" not in tagged["emission_state"]
    off = stats(build(tagged=False), aim_at_glass=False)
    assert "glass_triangles_aimed_at" not in off["emission_state"]
    assert any("no portal faces" in w for w in off["warnings"])


@pytest.mark.parametrize("emission", ["portal", "portal+adaptive"])
def test_a_tag_that_makes_no_portal_does_not_let_the_glass_stand_in(emission):
    """An opening frame of one sliver (area 5e-19 m², kept: only exact zeros are dropped)
    spans no hull, so there are no portals; the scene is still tagged, so the glass does not
    stand in for them either, and the warnings say both."""
    scene = build(tagged=False)
    sliver = np.array([[1.0, 0.0, 1.0], [2.0, 0.0, 1.0], [1.5, 1e-18, 1.0]])
    scene.add_mesh(sliver, np.array([[0, 1, 2]]), material=fx.Black(), portal=[3],
                   name="sliver_frame")
    st = fx.Session(scene, emission=emission, rays_per_pass=1 << 12).stats()
    assert "glass_triangles_aimed_at" not in st["emission_state"]
    assert any("no convex hull" in w for w in st["warnings"]), st["warnings"]
    assert any("no portal faces" in w for w in st["warnings"]), st["warnings"]

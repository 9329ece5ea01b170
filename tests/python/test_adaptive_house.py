"""Issue 4 on the article's house (scenes/house/make_house.py): the learned emission densities
are unbiased against `uniform` over the camera's measurement region and at every sensor, while
the density is rebuilt after every pass.

- `adaptive` on `house` (no portal tags), its position quadtrees refining during the run;
- `portal+adaptive` on `house_tagged` (every window tagged), and on `house`, where it has no
  portal faces and (with aim_at_glass off) no glass standing in for them, says so and is
  `adaptive` (bit for bit), so it agrees as `adaptive` does.
  Skipped while the core says the strategy is "not available".

The snow variant's test is test_adaptive_snow_house.py; the renders and the agreement
(within 4σ, each σ small enough to mean something) are house_renders.py's.
"""
import numpy as np
import pytest

import fenestra as fx

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

from house_renders import (MIN_REBUILDS, RAYS_PER_PASS, SEEDS, assert_agrees,  # noqa: E402
                           assert_learned_and_rebuilt, load_scene, render)


@pytest.fixture(scope="module")
def scenes():
    return {stem: load_scene(stem) for stem in ("house", "house_tagged")}


@pytest.fixture(scope="module")
def uniform_house(scenes):
    """The reference for `house` and `house_tagged` (the same scene but for the tags, which
    `uniform` ignores; test_portal_adaptive_agrees_with_uniform_on_the_tagged_house checks)."""
    return render(scenes["house"], "house", "uniform")


@pytest.fixture(scope="module")
def adaptive_house(scenes):
    return render(scenes["house"], "house", "adaptive")


def test_adaptive_agrees_with_uniform_on_the_house(scenes, uniform_house, adaptive_house):
    assert not scenes["house"].portal_tags.any()
    assert_learned_and_rebuilt(adaptive_house, uniform_house)
    assert_agrees(uniform_house, adaptive_house)


def _portal_adaptive_or_skip(scene):
    try:
        fx.Session(scene, emission="portal+adaptive", seed=0, rays_per_pass=RAYS_PER_PASS)
    except ValueError as e:
        if "not available" in str(e):
            pytest.skip(f"emission 'portal+adaptive': {e}")
        raise


def _same_but_tags(a, b):
    """The two scenes differ in their portal tags only, and `uniform` renders them bit for bit
    the same."""
    for attr in ("vertices", "triangles", "material_ids"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr), err_msg=attr)
    assert [repr(m) for m in a.materials] == [repr(m) for m in b.materials]
    assert repr(a.sky) == repr(b.sky) and repr(a.sun) == repr(b.sun)
    assert tuple(a.region) == tuple(b.region)
    out = []
    for scene in (a, b):
        s = fx.Session(scene, emission="uniform", seed=9, rays_per_pass=1 << 14)
        s.run(passes=3)
        out.append([getattr(s, f)().tobytes() for f in ("image", "illuminance")])
    assert out[0] == out[1]


def test_portal_adaptive_agrees_with_uniform_on_the_tagged_house(scenes, request):
    """Every window tagged, and the house is light-tight but for its panes; part of the light
    still reaches them after a bounce outside (reveals, facade, roof, ground), which only the
    defensive share emits. Unbiased means that light is in the estimate and in its σ."""
    tagged = scenes["house_tagged"]
    _portal_adaptive_or_skip(tagged)
    assert tagged.portal_tags.any() and not scenes["house"].portal_tags.any()
    _same_but_tags(scenes["house"], tagged)
    uniform_house = request.getfixturevalue("uniform_house")
    run = render(tagged, "house_tagged", "portal+adaptive")
    assert not any("no portal faces" in w for w in run.stats["warnings"]), run.stats["warnings"]
    assert_learned_and_rebuilt(run, uniform_house)
    assert_agrees(uniform_house, run)


def test_portal_adaptive_without_portal_faces_warns_and_agrees(scenes, request):
    """No portal faces, and aim_at_glass off: a warning, and `adaptive` itself (the same rays
    from the same seed, learning and rebuilding alike), so it agrees with `uniform` exactly
    when `adaptive` does: the full comparison is run on the `adaptive` render."""
    scene = scenes["house"]
    _portal_adaptive_or_skip(scene)
    out = {}
    for emission in ("adaptive", "portal+adaptive"):
        # aim_at_glass off: on, the glass would stand in for the portal faces.
        s = fx.Session(scene, emission=emission, seed=SEEDS["adaptive"], rays_per_pass=1 << 15,
                       aim_at_glass=False)
        s.run(passes=MIN_REBUILDS + 2)
        out[emission] = s
    pa, ad = out["portal+adaptive"], out["adaptive"]
    st = pa.stats()
    assert st["emission"] == "portal+adaptive"
    assert any("no portal faces" in w for w in st["warnings"]), st["warnings"]
    assert not ad.stats()["warnings"]
    # The same learned state; memory_bytes also counts per-thread feedback buffers, made for
    # whichever worker threads the scheduler ran, so it only has to respect the bound.
    pa_state, ad_state = dict(st["emission_state"]), dict(ad.stats()["emission_state"])
    for state in (pa_state, ad_state):
        assert state.pop("memory_bytes") <= state["memory_bound_bytes"]
    assert pa_state == ad_state
    assert st["emission_state"]["learned"] == 1.0
    for f in ("luminance", "luminance_error", "illuminance", "illuminance_error"):
        assert getattr(pa, f)().tobytes() == getattr(ad, f)().tobytes(), f
    assert st["useful_fraction_per_pass"] == ad.stats()["useful_fraction_per_pass"]
    uniform_house = request.getfixturevalue("uniform_house")
    adaptive_house = request.getfixturevalue("adaptive_house")
    assert_agrees(uniform_house, adaptive_house)

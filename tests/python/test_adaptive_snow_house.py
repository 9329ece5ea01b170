"""Issue 4 on the article's house, its snow variant (ground ρ 0.85; scenes/house/make_house.py):
`adaptive` agrees with `uniform` over the camera's measurement region and at every sensor,
while the density is rebuilt after every pass, though much of the light enters after a
reflection from the ground, which a density learned from the first passes must not lose.
The renders and the agreement are house_renders.py's, shared with test_adaptive_house.py.
"""
import pytest

import fenestra as fx

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

from house_renders import assert_agrees, assert_learned_and_rebuilt, load_scene, render  # noqa: E402


def test_adaptive_agrees_with_uniform_on_the_snow_house():
    """Ground ρ 0.85: light reflected by the snow enters through every window."""
    scene = load_scene("house_snow")
    assert not scene.portal_tags.any()
    uniform = render(scene, "house_snow", "uniform")
    run = render(scene, "house_snow", "adaptive")
    assert_learned_and_rebuilt(run, uniform)
    assert_agrees(uniform, run)

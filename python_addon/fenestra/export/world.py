"""The world: sky (CIE 1-16, uniform, table file or none) and sun, from `world.fenestra`."""
from __future__ import annotations

import math
from typing import Callable

import bpy

from .. import _core
from ..skyfile import read_sky_table
from .sun import SunSpec, sun_spec


def make_sky(settings, sun: SunSpec, warn: Callable[[str], None]):
    model = settings.sky_model
    e_h = settings.horizontal_illuminance
    if model == "NONE":
        return None
    if model == "UNIFORM":
        return _core.Sky.uniform(e_h / math.pi)  # E_h = pi L for a uniform hemisphere
    if model == "TABLE":
        if not settings.table_path:
            raise ValueError("sky table: no file chosen in the World panel")
        theta, phi, values = read_sky_table(bpy.path.abspath(settings.table_path))
        sky = _core.Sky.table(theta, phi, values)
        if e_h > 0 and sky.horizontal_illuminance > 0:
            sky = _core.Sky.table(theta, phi, values * (e_h / sky.horizontal_illuminance))
        return sky
    if e_h <= 0:
        warn("CIE sky with zero horizontal illuminance: the sky is black")
        return None
    elevation = sun.elevation
    if elevation < 0:
        warn(f"the sun is {-elevation:.2f} deg below the horizon; the CIE sky is evaluated "
             f"with the sun on the horizon")
    return _core.Sky.cie(settings.cie_type, min(max(elevation, 0.0), 90.0), sun.azimuth,
                         horizontal_illuminance=e_h)


def sky_and_sun(scene, depsgraph, warn: Callable[[str], None]):
    """(fx.Sky or None, fx.Sun or None, SunSpec) for the scene's world."""
    world = scene.world
    if world is None:
        warn("the scene has no World: black sky, no sun")
        return None, None, None
    settings = world.fenestra
    spec = sun_spec(settings, depsgraph, warn)
    sky = make_sky(settings, spec, warn)
    sun = None
    if settings.use_sun and spec.normal_illuminance > 0:
        if spec.elevation > 0:
            sun = _core.Sun(spec.elevation, spec.azimuth, spec.normal_illuminance,
                            spec.angular_diameter)
        else:
            warn(f"the sun ({spec.source}) is below the horizon: no direct sun")
    return sky, sun, spec

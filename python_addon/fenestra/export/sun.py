"""The sun: from a Sun lamp's orientation (it shines along its local -Z, so +Z of its world
matrix points toward the sun), from place and time (NOAA), or from given angles."""
from __future__ import annotations

import calendar
import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .. import solar

DEFAULT_ANGULAR_DIAMETER = 0.53
# CIE skies whose luminance does not depend on where the sun is: ISO 15469 types 1, 3 and 5
# (indicatrix c = e = 0) and the traditional overcast sky, 16.
SUN_FREE_CIE_TYPES = {1, 3, 5, 16}


@dataclass
class SunSpec:
    elevation: float
    azimuth: float
    normal_illuminance: float
    angular_diameter: float = DEFAULT_ANGULAR_DIAMETER
    source: str = ""


def from_matrix(matrix: np.ndarray) -> tuple[float, float]:
    """(elevation, azimuth) of the direction toward the sun for a Sun lamp's world matrix."""
    return solar.elevation_azimuth(matrix[:3, 2])


def sun_lamps(depsgraph) -> list:
    """(original object, world matrix) of every visible Sun lamp in the evaluated depsgraph."""
    from .mesh import matrix_array
    lamps = []
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type == "LIGHT" and obj.data.type == "SUN":
            lamps.append((obj.original, matrix_array(inst.matrix_world), obj.data))
    return lamps


def sun_spec(world_settings, depsgraph, warn: Callable[[str], None]) -> Optional[SunSpec]:
    """Where the sun is (even when it adds no direct light: the CIE skies need it)."""
    s = world_settings
    if s.sun_position == "LOCATION":
        if not 1 <= s.day <= calendar.monthrange(s.year, s.month)[1]:
            raise ValueError(f"sun date {s.year}-{s.month:02d}-{s.day:02d} does not exist")
        p = solar.solar_position(s.latitude, s.longitude, s.year, s.month, s.day, s.time,
                                 s.utc_offset, apply_refraction=s.use_refraction)
        return SunSpec(p.elevation, p.azimuth, s.sun_normal_illuminance,
                       source=f"NOAA at {s.latitude:.4f}, {s.longitude:.4f}, "
                              f"{s.year}-{s.month:02d}-{s.day:02d} {s.time:.3f} h "
                              f"(UTC{s.utc_offset:+g})")
    if s.sun_position == "MANUAL":
        return SunSpec(s.sun_elevation, s.sun_azimuth, s.sun_normal_illuminance, source="manual")
    lamps = sun_lamps(depsgraph)
    chosen = None
    if s.sun_object is not None:
        chosen = next((l for l in lamps if l[0] == s.sun_object.original), None)
        if chosen is None:
            warn(f"Sun lamp '{s.sun_object.name}' is not in the rendered scene")
    elif lamps:
        chosen = lamps[0]
        if len(lamps) > 1:
            warn(f"{len(lamps)} Sun lamps; using '{chosen[0].name}' (choose one in the World "
                 f"panel)")
    if chosen is None:
        # Said only where the sun matters: its direct light, or a CIE sky that brightens
        # toward it.
        missing = [what for what, matters in
                   (("no direct sun", s.use_sun),
                    ("the CIE sky uses the manual sun elevation and azimuth",
                     s.sky_model == "CIE" and s.cie_type not in SUN_FREE_CIE_TYPES)) if matters]
        if s.sun_object is None and missing:
            warn(f"no Sun lamp in the scene: {'; '.join(missing)}")
        return SunSpec(s.sun_elevation, s.sun_azimuth, 0.0, source="no lamp")
    obj, matrix, light = chosen
    elevation, azimuth = from_matrix(matrix)
    diameter = math.degrees(light.angle) if light.angle > 0 else DEFAULT_ANGULAR_DIAMETER
    return SunSpec(elevation, azimuth, light.fenestra.normal_illuminance,
                   min(max(diameter, 1e-3), 89.0), source=f"lamp '{obj.name}'")

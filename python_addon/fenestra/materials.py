"""Material constructors with the names of DESIGN.md; every surface is two-sided."""
from __future__ import annotations

from typing import Sequence, Union

from . import _core

Colour = Union[float, Sequence[float]]


def _rgb(value: Colour, what: str) -> tuple[float, float, float]:
    if isinstance(value, (int, float)):
        return (float(value),) * 3
    values = tuple(float(v) for v in value)
    if len(values) != 3:
        raise ValueError(f"{what} must be a number or 3 RGB values, got {len(values)} values")
    return values  # type: ignore[return-value]


def Diffuse(reflectance: Colour = 0.5) -> _core.Material:
    """Lambertian reflector; reflectance a number or linear RGB in [0, 1]."""
    return _core.Material.diffuse(_rgb(reflectance, "diffuse reflectance"))


def Black() -> _core.Material:
    """Absorbs everything."""
    return _core.Material.black()


def Glass(ior: float = 1.52, transmissivity: float = 1.0) -> _core.Material:
    """Thin clear glass; transmissivity is internal, at normal incidence (0.96 for 6 mm float)."""
    return _core.Material.glass(float(ior), float(transmissivity))


def Emitter(luminance: Colour, reflectance: Colour = 0.0) -> _core.Material:
    """Lambertian emitting surface of the given luminance (cd/m²) on both sides."""
    return _core.Material.emitter(_rgb(luminance, "emitter luminance"),
                                  _rgb(reflectance, "emitter reflectance"))

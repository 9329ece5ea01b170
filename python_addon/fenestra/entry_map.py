"""The viewport's ray-entry display: Session.ray_entries() as a false-colour heat map of where
emitted rays first land in view, so a user sees where the emission strategy sends its rays
(what `portal` aims at, what `adaptive` has learned). No Blender imports."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .false_colour import colour_map

PERCENTILE = 99.0  # of the entered pixels: the top of the colour scale


@dataclass(frozen=True)
class EntryMap:
    rgb: np.ndarray  # (H, W, 3) float32 sRGB display colours, row 0 at the top
    top: float  # entries per emitted ray and pixel at the top colour (0: no ray entered)
    in_view: float  # fraction of the emitted rays that entered the view


def entry_map(entries: np.ndarray, percentile: float = PERCENTILE) -> EntryMap:
    """Linear from 0 to the `percentile`-th percentile of the pixels any ray entered, saturating
    above: with the maximum, a few pixels that happen to see a sun patch at a grazing angle
    would leave the rest of the view dark."""
    e = np.asarray(entries, dtype=np.float64)
    entered = e[e > 0]
    top = float(np.percentile(entered, percentile)) if entered.size else 0.0
    t = e / top if top > 0 else np.zeros_like(e)
    return EntryMap(colour_map(t), top, float(e.sum()))


def caption(m: EntryMap) -> str:
    """The header's legend: how many rays land in view, and what yellow means."""
    return (f"ray entries: {100 * m.in_view:.3g}% of rays land in view, "
            f"yellow {m.top:.2g}+ per ray per pixel")

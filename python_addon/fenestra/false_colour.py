"""The false-colour palette the viewport displays share (sensor grids' illuminance, the ray-entry
heat map): Viridis, as in the command line's false-colour images. No Blender imports."""
from __future__ import annotations

import numpy as np

# Viridis, sRGB.
VIRIDIS = np.array([(0x44, 0x01, 0x54), (0x47, 0x2d, 0x7b), (0x3b, 0x52, 0x8b),
                    (0x2c, 0x72, 0x8e), (0x21, 0x91, 0x8c), (0x28, 0xae, 0x80),
                    (0x5e, 0xc9, 0x62), (0xad, 0xdc, 0x30), (0xfd, 0xe7, 0x25)],
                   dtype=np.float32) / 255.0


def colour_map(t: np.ndarray) -> np.ndarray:
    """sRGB colours (..., 3) for t in [0, 1] (clamped), interpolated in the Viridis table."""
    t = np.clip(np.nan_to_num(np.asarray(t, dtype=np.float64)), 0.0, 1.0)
    x = t * (len(VIRIDIS) - 1)
    i = np.minimum(x.astype(np.int64), len(VIRIDIS) - 2)
    f = (x - i)[..., None]
    return ((1 - f) * VIRIDIS[i] + f * VIRIDIS[i + 1]).astype(np.float32)


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function undone (IEC 61966-2-1), elementwise, float32."""
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)

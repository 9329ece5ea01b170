"""Sky luminance tables as CSV files, for `fx.Sky.table` and the Blender world panel.

Format (one sample per line, comma-separated, UTF-8):

    # comments start with '#'; blank lines are ignored
    theta_deg,phi_deg,luminance_cdm2      <- optional header line (any non-numeric first line)
    0,0,5234.1
    0,10,5234.1
    ...
    90,350,1890.0

- theta_deg: zenith angle in degrees, 0 (zenith) to 90 (horizon); both ends must be present.
- phi_deg: azimuth in degrees clockwise from north (0 north, 90 east), from 0 and below 360
  (a 360 column may be given if it repeats the 0 column).
- luminance_cdm2: sky luminance in cd/m² toward (theta, phi), finite and >= 0.

The rows must form a full grid: every theta with every phi, in any order, each pair once.
Between samples the sky is bilinear in (theta, phi); below the horizon it is black.
"""
from __future__ import annotations

import csv
import io
import pathlib

import numpy as np


def parse_sky_table(text: str, source: str = "sky table") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta_deg (T,), phi_deg (P,), luminance (T, P)) from the CSV text; ValueError naming
    `source` and the line on bad input."""
    rows: list[tuple[float, float, float]] = []
    first = True
    for number, line in enumerate(io.StringIO(text), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = next(csv.reader([stripped]))
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if first:  # a header line
                first = False
                continue
            raise ValueError(f"{source}, line {number}: expected numbers, got {stripped!r}") from None
        first = False
        if len(values) != 3:
            raise ValueError(f"{source}, line {number}: expected 3 values (theta_deg, phi_deg, "
                             f"luminance_cdm2), got {len(values)}")
        rows.append((values[0], values[1], values[2]))
    if not rows:
        raise ValueError(f"{source}: no samples")
    data = np.asarray(rows, dtype=np.float64)
    theta, ti = np.unique(data[:, 0], return_inverse=True)
    phi, pi = np.unique(data[:, 1], return_inverse=True)
    grid = np.full((len(theta), len(phi)), np.nan)
    count = np.zeros((len(theta), len(phi)), dtype=np.int64)
    np.add.at(count, (ti, pi), 1)
    if (count > 1).any():
        i, j = np.argwhere(count > 1)[0]
        raise ValueError(f"{source}: sample theta={theta[i]:g}, phi={phi[j]:g} appears "
                         f"{count[i, j]} times")
    if (count == 0).any():
        i, j = np.argwhere(count == 0)[0]
        raise ValueError(f"{source}: not a full grid: no sample at theta={theta[i]:g}, "
                         f"phi={phi[j]:g} ({len(rows)} samples for {len(theta)} theta x "
                         f"{len(phi)} phi values)")
    grid[ti, pi] = data[:, 2]
    return theta, phi, grid


def read_sky_table(path: str | pathlib.Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`parse_sky_table` of a file."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ValueError(f"cannot read sky table {path}: {error.strerror or error}") from None
    return parse_sky_table(text, str(path))


def write_sky_table(path: str | pathlib.Path, theta_deg, phi_deg, luminance) -> None:
    """Writes the format above (with a header line)."""
    theta_deg, phi_deg = np.asarray(theta_deg, float), np.asarray(phi_deg, float)
    luminance = np.asarray(luminance, float).reshape(len(theta_deg), len(phi_deg))
    with open(path, "w", newline="", encoding="utf-8") as f:
        f.write("theta_deg,phi_deg,luminance_cdm2\n")
        for i, t in enumerate(theta_deg):
            for j, p in enumerate(phi_deg):
                f.write(f"{t!r},{p!r},{luminance[i, j]!r}\n")

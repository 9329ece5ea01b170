"""What the daylit scene scripts share: a clear sky with its sun, the receivers, and where the
sunbeam through a pane lands (each script prints it; its docstring cites the figures)."""
from __future__ import annotations

import _paths  # noqa: F401

import numpy as np

import fenestra as fx
from fenestra.geometry import raycast


def clear_sky_and_sun(scene: fx.Scene, elevation: float, azimuth: float, sky_horizontal: float,
                      sun_normal: float) -> None:
    """CIE type 12 (clear) scaled to `sky_horizontal` lux, and the sun of `sun_normal` lux."""
    scene.sky = fx.Sky.cie(12, elevation, azimuth, horizontal_illuminance=sky_horizontal)
    scene.sun = fx.Sun(elevation, azimuth, sun_normal)


def receivers(scene: fx.Scene, camera: dict, sensor_points, region: tuple) -> None:
    """The camera (fx.Camera's keywords), sensors facing up, and the measurement region."""
    scene.camera = fx.Camera(**camera)
    points = np.array(sensor_points, dtype=np.float64)
    scene.sensors = fx.Sensors(points, np.tile([0.0, 0.0, 1.0], (len(points), 1)))
    scene.region = region


def mesh_names(scene: fx.Scene) -> np.ndarray:
    """The mesh name of every triangle."""
    names = np.empty(scene.triangle_count, dtype=object)
    for name, first, count in scene.meshes:
        names[first:first + count] = name
    return names


def sunbeam(scene: fx.Scene, targets: np.ndarray, opaque: np.ndarray,
            distance: float = 60.0) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Parallel sun rays aimed at `targets` (points on a pane) from `distance` away, traced
    through the triangles where `opaque` is true (glass ignored). Returns {mesh name: first-hit
    points} of the rays that reach their target unshaded, and the mask of those rays."""
    v = np.asarray(scene.sun.direction, dtype=np.float64)
    names = mesh_names(scene)[opaque]
    origins = targets + distance * v
    t, hit = raycast(scene.vertices, scene.triangles[opaque], origins,
                     np.tile(-v, (len(origins), 1)))
    through = (hit >= 0) & (t > distance - 1e-6)
    points = origins + t[:, None] * -v
    hit_names = names[hit[through]]
    return {str(m): points[through][hit_names == m] for m in np.unique(hit_names)}, through


def pane_grid(corner, edge_a, edge_b, n: int, margin: float = 0.01) -> np.ndarray:
    """An n x n grid of points on the parallelogram corner + s edge_a + t edge_b."""
    s, t = np.meshgrid(np.linspace(margin, 1 - margin, n), np.linspace(margin, 1 - margin, n))
    return (np.asarray(corner, float) + s.reshape(-1, 1) * np.asarray(edge_a, float)
            + t.reshape(-1, 1) * np.asarray(edge_b, float))


def print_patch(patch: dict[str, np.ndarray], prefix: str = "", width: int = 16) -> None:
    """One line per mesh the beam lands on: its share of the beam and its bounding box."""
    total = sum(len(p) for p in patch.values())
    for name, p in sorted(patch.items(), key=lambda kv: -len(kv[1])):
        lo, hi = p.min(axis=0), p.max(axis=0)
        print(f"  {prefix}{name:{width}s} {100 * len(p) / total:5.1f}%  "
              f"x {lo[0]:.2f}..{hi[0]:.2f}  y {lo[1]:.2f}..{hi[1]:.2f}  z {lo[2]:.2f}..{hi[2]:.2f}")

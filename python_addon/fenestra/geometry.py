"""Triangle meshes for building scenes by script: rectangles (with rectangular holes), boxes,
spheres. Each returns (vertices (N,3) float64, triangles (M,3) int64)."""
from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

Mesh = tuple[np.ndarray, np.ndarray]
Hole = tuple[float, float, float, float]  # (u0, v0, u1, v1) in the rectangle's own coordinates


def rectangle(origin: Sequence[float], u: Sequence[float], v: Sequence[float],
              holes: Iterable[Hole] = ()) -> Mesh:
    """The rectangle origin + s*u + t*v for s, t in [0, 1], minus rectangular holes given in
    metres along u and v. Split into grid cells at the hole edges, so no cell straddles one."""
    origin, u, v = (np.asarray(a, dtype=np.float64) for a in (origin, u, v))
    lu, lv = np.linalg.norm(u), np.linalg.norm(v)
    holes = [tuple(map(float, h)) for h in holes]
    for h in holes:
        if not (0 <= h[0] < h[2] <= lu + 1e-12 and 0 <= h[1] < h[3] <= lv + 1e-12):
            raise ValueError(f"hole {h} is not inside the {lu:g} x {lv:g} m rectangle")
    us = np.unique(np.clip([0.0, lu, *[h[0] for h in holes], *[h[2] for h in holes]], 0, lu))
    vs = np.unique(np.clip([0.0, lv, *[h[1] for h in holes], *[h[3] for h in holes]], 0, lv))
    grid = origin + (us[None, :, None] / lu) * u + (vs[:, None, None] / lv) * v
    vertices = grid.reshape(-1, 3)
    nu = len(us)
    triangles = []
    for j in range(len(vs) - 1):
        for i in range(nu - 1):
            cu, cv = 0.5 * (us[i] + us[i + 1]), 0.5 * (vs[j] + vs[j + 1])
            if any(h[0] <= cu <= h[2] and h[1] <= cv <= h[3] for h in holes):
                continue
            a, b, c, d = j * nu + i, j * nu + i + 1, (j + 1) * nu + i + 1, (j + 1) * nu + i
            triangles += [(a, b, c), (a, c, d)]
    return vertices, np.asarray(triangles, dtype=np.int64).reshape(-1, 3)


def merge(*meshes: Mesh) -> Mesh:
    """One mesh from several."""
    vertices, triangles, base = [], [], 0
    for v, t in meshes:
        vertices.append(v)
        triangles.append(t + base)
        base += len(v)
    return np.vstack(vertices), np.vstack(triangles)


def box(lo: Sequence[float], hi: Sequence[float]) -> Mesh:
    """The six faces of an axis-aligned box."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    dx, dy, dz = (x1 - x0, 0, 0), (0, y1 - y0, 0), (0, 0, z1 - z0)
    return merge(rectangle((x0, y0, z0), dx, dy), rectangle((x0, y0, z1), dx, dy),
                 rectangle((x0, y0, z0), dx, dz), rectangle((x0, y1, z0), dx, dz),
                 rectangle((x0, y0, z0), dy, dz), rectangle((x1, y0, z0), dy, dz))


def icosphere(center: Sequence[float], radius: float, subdivisions: int) -> Mesh:
    """A sphere from a subdivided icosahedron: near-uniform triangles, 20 * 4**n of them."""
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = [np.asarray(p, dtype=np.float64) / np.linalg.norm(p) for p in verts]
    for _ in range(subdivisions):
        midpoint: dict[tuple[int, int], int] = {}

        def mid(a: int, b: int) -> int:
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                midpoint[key] = len(v) - 1
            return midpoint[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return (np.asarray(center, dtype=np.float64) + radius * np.asarray(v),
            np.asarray(faces, dtype=np.int64))

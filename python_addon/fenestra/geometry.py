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


def weld(mesh: Mesh, tolerance: float = 1e-9) -> Mesh:
    """The same triangles with coincident vertices merged (positions snapped to a `tolerance`
    grid), so faces that touch share vertex indices and form one connected group. Triangles that
    collapse to fewer than three distinct vertices are dropped."""
    vertices, triangles = mesh
    keys = np.round(np.asarray(vertices, dtype=np.float64) / tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    tris = inverse[np.asarray(triangles, dtype=np.int64)]
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    return np.asarray(vertices, dtype=np.float64)[first], tris[keep]


def slab(lo: Sequence[float], hi: Sequence[float], axis: int,
         holes: Iterable[Hole] = ()) -> tuple[Mesh, list[Mesh]]:
    """A solid wall: the axis-aligned box lo..hi pierced through its thickness (along world
    `axis`, 0 = x or 1 = y) by rectangular holes. Holes are (a0, z0, a1, z1) in world
    coordinates, a along the wall's length (y for axis 0, x for axis 1), z up, and must lie
    strictly inside the wall's face. Returns (shell, reveals): the shell is the two faces with
    the holes cut out plus the four edge faces; reveals[i] is hole i's sill, jambs and head,
    welded into one connected mesh (what a user marks as the frame of an open aperture)."""
    if axis not in (0, 1):
        raise ValueError("slab axis must be 0 (x) or 1 (y)")
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    ax_t, ax_a = axis, 1 - axis
    holes = [tuple(map(float, h)) for h in holes]
    for a0, z0, a1, z1 in holes:
        if not (lo[ax_a] < a0 < a1 < hi[ax_a] and lo[2] < z0 < z1 < hi[2]):
            raise ValueError(f"hole {(a0, z0, a1, z1)} is not strictly inside the wall face")

    def point(a: float = 0.0, z: float = 0.0, t: float = 0.0) -> np.ndarray:
        p = np.zeros(3)
        p[ax_a], p[2], p[ax_t] = a, z, t
        return p

    vec = point  # an edge vector: the same mapping from (a, z, t) to world axes

    la, lz, lt = hi[ax_a] - lo[ax_a], hi[2] - lo[2], hi[ax_t] - lo[ax_t]
    local = [(a0 - lo[ax_a], z0 - lo[2], a1 - lo[ax_a], z1 - lo[2]) for a0, z0, a1, z1 in holes]
    faces = [rectangle(point(lo[ax_a], lo[2], t), vec(a=la), vec(z=lz), holes=local)
             for t in (lo[ax_t], hi[ax_t])]
    faces += [rectangle(point(a, lo[2], lo[ax_t]), vec(t=lt), vec(z=lz))
              for a in (lo[ax_a], hi[ax_a])]
    faces += [rectangle(point(lo[ax_a], z, lo[ax_t]), vec(a=la), vec(t=lt))
              for z in (lo[2], hi[2])]
    reveals = []
    for a0, z0, a1, z1 in holes:
        reveals.append(weld(merge(
            *[rectangle(point(a0, z, lo[ax_t]), vec(a=a1 - a0), vec(t=lt)) for z in (z0, z1)],
            *[rectangle(point(a, z0, lo[ax_t]), vec(z=z1 - z0), vec(t=lt)) for a in (a0, a1)])))
    return merge(*faces), reveals


def raycast(vertices: np.ndarray, triangles: np.ndarray, origins: np.ndarray,
            directions: np.ndarray, t_min: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """First hit of each ray against the triangles (brute force, for checking small scenes by
    script): returns (t (R,) with inf for a miss, triangle index (R,) with -1 for a miss)."""
    v = np.asarray(vertices, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    o = np.atleast_2d(np.asarray(origins, dtype=np.float64))
    d = np.atleast_2d(np.asarray(directions, dtype=np.float64))
    p0, e1, e2 = v[tri[:, 0]], v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]
    best_t = np.full(len(o), np.inf)
    best_i = np.full(len(o), -1, dtype=np.int64)
    for start in range(0, len(o), 256):  # Moller-Trumbore, rays x triangles per chunk
        oo, dd = o[start:start + 256, None, :], d[start:start + 256, None, :]
        pvec = np.cross(dd, e2[None])
        det = np.einsum("rtk,tk->rt", pvec, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = oo - p0[None]
            u = np.einsum("rtk,rtk->rt", s, pvec) * inv
            q = np.cross(s, e1[None])
            w = np.einsum("rtk,rtk->rt", dd, q) * inv
            t = np.einsum("rtk,tk->rt", q, e2) * inv
            hit = (np.abs(det) > 1e-14) & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > t_min)
        t = np.where(hit, t, np.inf)
        i = np.argmin(t, axis=1)
        best_t[start:start + 256] = t[np.arange(len(i)), i]
        best_i[start:start + 256] = np.where(np.isfinite(best_t[start:start + 256]), i, -1)
    return best_t, best_i

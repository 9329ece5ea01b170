"""Connected groups of triangles, for the scene tests that check how portals are marked."""
from __future__ import annotations

import numpy as np


def connected_components(triangles: np.ndarray) -> list[set[int]]:
    """Groups of triangles that share vertex indices (union-find over vertices): the vertex
    indices of each group."""
    parent: dict[int, int] = {}

    def find(a: int) -> int:
        while parent.setdefault(a, a) != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b, c in np.asarray(triangles, dtype=np.int64).tolist():
        parent[find(b)] = find(a)
        parent[find(c)] = find(a)
    groups: dict[int, set[int]] = {}
    for v in parent:
        groups.setdefault(find(v), set()).add(v)
    return list(groups.values())

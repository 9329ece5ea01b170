"""Sensor grids: mesh objects flagged `object.fenestra.is_sensor_grid`; one sensor per face at
its centre with its normal, in world space."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh import transform_normals, transform_points


@dataclass
class SensorGroup:
    object_name: str  # the original object, which receives the fenestra_lux attribute
    start: int
    count: int


def is_sensor_grid(obj) -> bool:
    return obj.type == "MESH" and obj.fenestra.is_sensor_grid


def face_centres_normals(mesh, matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = len(mesh.polygons)
    centres = np.empty(n * 3, dtype=np.float32)
    normals = np.empty(n * 3, dtype=np.float32)
    mesh.polygons.foreach_get("center", centres)
    mesh.polygons.foreach_get("normal", normals)
    centres = centres.reshape(-1, 3).astype(np.float64)
    normals = normals.reshape(-1, 3).astype(np.float64)
    return transform_points(centres, matrix), transform_normals(normals, matrix)

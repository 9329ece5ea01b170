"""Meshes: triangles of evaluated objects with numpy `foreach_get`, world matrices applied,
split by material, with the `fenestra_portal` face tags carried per triangle."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..properties import PORTAL_ATTRIBUTE

# Object types Blender can turn into a mesh with Object.to_mesh().
CONVERTIBLE = {"CURVE", "SURFACE", "META", "FONT"}


@dataclass
class MeshPart:
    """The triangles of one material slot of a mesh, in the mesh's local space."""
    material_index: int
    vertices: np.ndarray  # (N, 3) float64, only those the triangles use
    triangles: np.ndarray  # (M, 3) int64 into `vertices`
    portal: np.ndarray | None  # (M,) int32 face tags, None when the mesh has none


@dataclass
class MeshData:
    parts: list[MeshPart] = field(default_factory=list)
    triangle_count: int = 0


def face_attribute(mesh, name: str, data_type: str, dtype, warn=None) -> np.ndarray | None:
    """The FACE-domain attribute `name` as an array (one value per polygon), or None."""
    attribute = mesh.attributes.get(name)
    if attribute is None:
        return None
    if attribute.domain != "FACE" or attribute.data_type != data_type:
        if warn is not None:
            warn(f"mesh '{mesh.name}': attribute '{name}' is {attribute.data_type} on "
                 f"{attribute.domain}, expected {data_type} on FACE; ignored")
        return None
    values = np.empty(len(mesh.polygons), dtype=dtype)
    attribute.data.foreach_get("value", values)
    return values


def triangulate(mesh, warn=None) -> MeshData:
    """The loop triangles of `mesh` grouped by material index."""
    mesh.calc_loop_triangles()
    n_tris = len(mesh.loop_triangles)
    data = MeshData(triangle_count=n_tris)
    if n_tris == 0:
        return data
    vertices = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", vertices)
    vertices = vertices.reshape(-1, 3).astype(np.float64)
    triangles = np.empty(n_tris * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    triangles = triangles.reshape(-1, 3).astype(np.int64)
    material_index = np.empty(n_tris, dtype=np.int32)
    mesh.loop_triangles.foreach_get("material_index", material_index)

    tags = face_attribute(mesh, PORTAL_ATTRIBUTE, "INT", np.int32, warn)
    portal = None
    if tags is not None and tags.any():
        polygon = np.empty(n_tris, dtype=np.int32)
        mesh.loop_triangles.foreach_get("polygon_index", polygon)
        portal = tags[polygon]

    used = np.unique(material_index)
    if len(used) == 1:
        data.parts.append(MeshPart(int(used[0]), vertices, triangles, portal))
        return data
    for index in used:
        select = material_index == index
        tris = triangles[select]
        keep, inverse = np.unique(tris, return_inverse=True)
        data.parts.append(MeshPart(int(index), vertices[keep], inverse.reshape(-1, 3),
                                   None if portal is None else portal[select]))
    return data


def transform_points(points: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """Applies a 4x4 affine matrix to (N, 3) points; the identity leaves them bit-exact."""
    if np.array_equal(matrix, np.eye(4)):
        return points
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def transform_normals(normals: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """Normals through the inverse transpose of the matrix's linear part, renormalized."""
    linear = matrix[:3, :3]
    if np.array_equal(linear, np.eye(3)):
        return normals
    out = normals @ np.linalg.inv(linear)  # (M^-T n^T)^T = n M^-1
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return out / np.where(length > 0, length, 1.0)


def matrix_array(matrix) -> np.ndarray:
    return np.array([list(row) for row in matrix], dtype=np.float64)

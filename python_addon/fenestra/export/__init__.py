"""Blender → Fenestra: builds an fx.Scene (and camera and sensors) from an evaluated depsgraph,
with modifiers, instances and world matrices applied. One module per kind of datablock: mesh,
material, world (sky), sun, camera, sensors."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import _core
from .camera import convert_camera
from .material import MaterialConverter
from .mesh import CONVERTIBLE, MeshData, matrix_array, transform_points, triangulate
from .sensors import SensorGroup, face_centres_normals, is_sensor_grid
from .world import sky_and_sun


@dataclass
class Export:
    scene: object  # fx.Scene
    camera: object = None  # fx.Camera or None
    sensors: object = None  # fx.Sensors or None
    sensor_groups: list = field(default_factory=list)  # [SensorGroup]
    # Grids measured whose result cannot be stored (they share a mesh): an older result on
    # the mesh is removed, so that it is not shown as theirs.
    unstored_grids: list = field(default_factory=list)  # object names
    warnings: list = field(default_factory=list)  # each once
    seconds: float = 0.0
    triangle_count: int = 0


class _Warnings(list):
    def __call__(self, message: str) -> None:
        if message not in self:
            self.append(message)


def _material_for(obj, mesh, index: int):
    slots = obj.material_slots
    if index < len(slots) and slots[index].material is not None:
        return slots[index].material
    if mesh is not None and index < len(mesh.materials):
        return mesh.materials[index]
    return None


def export_depsgraph(depsgraph, *, camera_required: bool = True,
                     skip_hidden_render: bool = False) -> Export:
    """Everything Fenestra needs from the evaluated depsgraph. `skip_hidden_render` drops
    objects hidden for rendering (a viewport depsgraph still holds them)."""
    start = time.perf_counter()
    warn = _Warnings()
    scene = depsgraph.scene
    materials = MaterialConverter(warn)
    meshes: dict[int, MeshData] = {}
    records = []  # (name, MeshData, matrix, [material per part])
    sensor_records = []  # (name, centres, normals)
    camera = None
    unsupported: set[str] = set()
    counts: dict[str, int] = {}

    for inst in depsgraph.object_instances:
        obj = inst.object
        original = obj.original
        if skip_hidden_render and not inst.is_instance and original.hide_render:
            continue
        if obj.type == "CAMERA":
            if scene.camera is not None and original == scene.camera.original:
                camera = convert_camera(obj, inst.matrix_world, scene.render, warn)
            continue
        if obj.type == "LIGHT":
            if obj.data.type != "SUN":
                unsupported.add(f"{obj.data.type.lower()} light")
            continue
        if obj.type != "MESH" and obj.type not in CONVERTIBLE:
            if obj.type not in {"EMPTY", "ARMATURE", "LIGHT_PROBE", "SPEAKER", "LATTICE"}:
                unsupported.add(obj.type.lower())
            continue
        matrix = matrix_array(inst.matrix_world)
        name = original.name
        if inst.is_instance:
            parent = inst.parent.original.name if inst.parent is not None else "instance"
            k = counts[(parent, name)] = counts.get((parent, name), -1) + 1
            name = f"{parent}/{name}[{k}]"
        if obj.type == "MESH" and is_sensor_grid(obj):
            centres, normals = face_centres_normals(obj.data, matrix)
            sensor_records.append((name, original.name, centres, normals, inst.is_instance,
                                   original.data.as_pointer()))
            continue
        if obj.type == "MESH":
            mesh = obj.data
            key = mesh.as_pointer()
            if key not in meshes:
                meshes[key] = triangulate(mesh, warn)
            data = meshes[key]
        else:
            mesh = obj.to_mesh()
            data = triangulate(mesh, warn) if mesh is not None else MeshData()
        parts = [materials.convert(_material_for(obj, mesh, p.material_index))
                 for p in data.parts]
        if obj.type != "MESH":
            obj.to_mesh_clear()
        if data.parts:
            records.append((name, data, matrix, parts))

    for what in sorted(unsupported):
        warn(f"{what} objects are not supported and were skipped")

    fx_scene = _core.Scene()
    total = 0
    records.sort(key=lambda r: r[0])
    for name, data, matrix, mats in records:
        several = len(data.parts) > 1
        for part, material in zip(data.parts, mats):
            part_name = f"{name}:{part.material_index}" if several else name
            fx_scene.add_mesh(transform_points(part.vertices, matrix), part.triangles,
                              material=material, portal=part.portal, name=part_name)
            total += len(part.triangles)
    for message in fx_scene.warnings:
        warn(message)

    sky, sun, _spec = sky_and_sun(scene, depsgraph, warn)
    fx_scene.sky = sky
    fx_scene.sun = sun

    if camera is None and camera_required:
        raise ValueError("the scene has no camera (set Scene > Camera)")

    sensors, groups, unstored = None, [], []
    if sensor_records:
        sensor_records.sort(key=lambda r: r[0])
        # A result is stored on the grid's mesh: linked duplicates, measured apart, cannot
        # all keep theirs on the one mesh they share.
        grids_of_mesh: dict[int, list[str]] = {}
        for _name, original_name, _c, _n, instanced, mesh_key in sensor_records:
            if not instanced:
                grids_of_mesh.setdefault(mesh_key, []).append(original_name)
        for names in grids_of_mesh.values():
            if len(names) > 1:
                unstored += names
                warn(f"sensor grids {', '.join(repr(n) for n in names)} share one mesh (linked "
                     f"duplicates): each is measured, but their illuminance is not stored "
                     f"(Object > Relations > Make Single User > Object & Data)")
        points, normals, at = [], [], 0
        for name, original_name, centres, norms, instanced, mesh_key in sensor_records:
            points.append(centres)
            normals.append(norms)
            if not instanced and len(grids_of_mesh[mesh_key]) == 1:
                groups.append(SensorGroup(original_name, at, len(centres)))
            at += len(centres)
        if at:
            sensors = _core.Sensors(np.vstack(points), np.vstack(normals))

    return Export(fx_scene, camera, sensors, groups, unstored, list(warn),
                  time.perf_counter() - start, total)

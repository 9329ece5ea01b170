"""Fenestra scene file → Blender: one mesh object per mesh range of the scene, its material as a
Principled BSDF (with the Fenestra material settings where the BSDF cannot say it: black,
glass transmissivity, emitter luminance), the portal tags as the INT face attribute
fenestra_portal, the camera, the sky and sun as the World's Fenestra settings, and the sensors
as a sensor-grid object (one small square face per sensor, centred on it, facing its normal).

Exporting the result (export.export_depsgraph) gives back the same scene: the same triangles,
materials and tags, the same camera, sky, sun and sensors, up to float32 rounding. Used by
`scenes/*/make_*_blend.py` and by File > Import > Fenestra Scene.
"""
from __future__ import annotations

import math
import pathlib
import re
from dataclasses import dataclass, field

import bpy
import numpy as np

from .properties import PORTAL_ATTRIBUTE

SENSOR_SIZE = 0.1  # side of a sensor's square face, metres


@dataclass
class Imported:
    objects: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    camera: object = None
    sensors: object = None
    warnings: list = field(default_factory=list)


def _material_key(m) -> tuple:
    return (m.kind, tuple(round(v, 9) for v in m.reflectance), round(m.ior, 9),
            round(m.transmissivity, 9), tuple(round(v, 9) for v in m.luminance))


def _material_name(m) -> str:
    r = m.reflectance
    grey = r[0] == r[1] == r[2]
    colour = f"{r[0]:g}" if grey else f"{r[0]:g} {r[1]:g} {r[2]:g}"
    if m.kind == "diffuse":
        return f"Diffuse {colour}"
    if m.kind == "black":
        return "Black"
    if m.kind == "glass":
        return f"Glass {m.ior:g} ({m.transmissivity:g})"
    return f"Emitter {max(m.luminance):g} cd/m2"


def make_material(m, name: str | None = None):
    """A Blender material that the exporter maps back to the fx material `m`."""
    mat = bpy.data.materials.new(name or _material_name(m))
    mat.use_nodes = True
    bsdf = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    inputs = bsdf.inputs

    def set_input(names, value):
        for n in names:
            socket = inputs.get(n)
            if socket is not None:
                socket.default_value = value
                return

    reflectance = tuple(float(v) for v in m.reflectance)
    settings = mat.fenestra
    if m.kind == "diffuse":
        set_input(("Base Color",), (*reflectance, 1.0))
        mat.diffuse_color = (*reflectance, 1.0)
    elif m.kind == "black":
        set_input(("Base Color",), (0.0, 0.0, 0.0, 1.0))
        settings.type = "BLACK"
        mat.diffuse_color = (0.0, 0.0, 0.0, 1.0)
    elif m.kind == "glass":
        set_input(("Transmission", "Transmission Weight"), 1.0)
        set_input(("Roughness",), 0.0)
        set_input(("IOR",), float(m.ior))
        settings.ior = float(m.ior)
        settings.transmissivity = float(m.transmissivity)
        mat.diffuse_color = (0.6, 0.8, 1.0, 0.3)
        mat.blend_method = "BLEND"
    else:  # emitter: colour x strength x the panel's luminance = its luminance
        luminance = tuple(float(v) for v in m.luminance)
        peak = max(luminance)
        colour = tuple(v / peak for v in luminance) if peak > 0 else (0.0, 0.0, 0.0)
        set_input(("Base Color",), (*reflectance, 1.0))
        set_input(("Emission", "Emission Color"), (*colour, 1.0))
        set_input(("Emission Strength",), 1.0)
        settings.emission_luminance = peak
        mat.diffuse_color = (1.0, 1.0, 0.9, 1.0)
    return mat


def mesh_from_triangles(name: str, vertices: np.ndarray, triangles: np.ndarray):
    """A mesh of triangles (no welding, no validation: the faces stay in the given order, so
    per-face data lines up)."""
    mesh = bpy.data.meshes.new(name)
    n = len(triangles)
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", np.asarray(vertices, dtype=np.float32).ravel())
    mesh.loops.add(3 * n)
    mesh.loops.foreach_set("vertex_index", np.asarray(triangles, dtype=np.int32).ravel())
    mesh.polygons.add(n)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * n, 3, dtype=np.int32))
    try:
        mesh.polygons.foreach_set("loop_total", np.full(n, 3, dtype=np.int32))
    except (AttributeError, TypeError, RuntimeError):  # Blender 4: derived from loop_start
        pass
    mesh.update(calc_edges=True)
    return mesh


def set_portal_tags(mesh, tags) -> None:
    attribute = mesh.attributes.get(PORTAL_ATTRIBUTE)
    if attribute is None:
        attribute = mesh.attributes.new(PORTAL_ATTRIBUTE, "INT", "FACE")
    attribute.data.foreach_set("value", np.asarray(tags, dtype=np.int32))


def make_camera(camera, scene, name: str = "Camera"):
    """A camera object matching fx.Camera `camera` (horizontal fov, resolution); the scene's
    camera and resolution are set."""
    from mathutils import Vector
    data = bpy.data.cameras.new(name)
    data.sensor_fit = "HORIZONTAL"
    data.sensor_width = 36.0
    data.lens = 18.0 / math.tan(math.radians(camera.fov) / 2)
    data.clip_end = 1000.0
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    position = Vector(camera.position)
    direction = Vector(camera.look_at) - position
    # Blender's camera looks along its local -Z with +Y up; rolled so +Y is as close to `up`
    # as the view direction allows.
    forward = direction.normalized()
    right = forward.cross(Vector(camera.up)).normalized()
    up = right.cross(forward)
    from mathutils import Matrix
    rotation = Matrix((right, up, -forward)).transposed()
    obj.matrix_world = Matrix.Translation(position) @ rotation.to_4x4()
    scene.camera = obj
    scene.render.resolution_x, scene.render.resolution_y = camera.width, camera.height
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    return obj


def _sensor_square(point, normal, size):
    n = np.asarray(normal, dtype=np.float64)
    n /= np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t = np.cross(n, helper)
    t /= np.linalg.norm(t)
    b = np.cross(n, t)  # (t, b, n) right-handed: t, b, -t, -b runs counter-clockwise about n
    h = size / 2
    p = np.asarray(point, dtype=np.float64)
    return [p + h * (t + b), p + h * (-t + b), p + h * (-t - b), p + h * (t - b)]


def make_sensor_grid(sensors, collection, name: str = "sensors", size: float = SENSOR_SIZE):
    """A sensor-grid object: one square face per sensor, centred on its point, facing its
    normal (the exporter's sensor is the face centre and normal)."""
    points = np.asarray(sensors.points, dtype=np.float64)
    normals = np.asarray(sensors.normals, dtype=np.float64)
    vertices = []
    for p, n in zip(points, normals):
        vertices.extend(_sensor_square(p, n, size))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [],
                     [tuple(range(4 * i, 4 * i + 4)) for i in range(len(points))])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    obj.fenestra.is_sensor_grid = True
    obj.display_type = "WIRE"
    return obj


_CIE = re.compile(r"CIE type (\d+), sun ([-\d.]+) deg elevation, ([-\d.]+) deg azimuth")


def set_sky_and_sun(fx_scene, world, table_path: pathlib.Path | None = None,
                    warnings: list | None = None) -> None:
    """World settings for the scene's sky and sun: a CIE sky from its description and its
    horizontal illuminance, else the sky's luminance table written to `table_path`; the sun as
    elevation, azimuth and normal illuminance (manual position)."""
    s = world.fenestra
    sky, sun = fx_scene.sky, fx_scene.sun
    description = repr(sky)
    match = _CIE.search(description)
    s.sun_position = "MANUAL"
    if match:
        s.sky_model = "CIE"
        s.cie_type = int(match.group(1))
        s.horizontal_illuminance = float(sky.horizontal_illuminance)
        s.sun_elevation, s.sun_azimuth = float(match.group(2)), float(match.group(3))
    elif "uniform" in description.lower():
        s.sky_model = "UNIFORM"
        s.horizontal_illuminance = float(sky.horizontal_illuminance)
    elif float(np.max(sky.values)) <= 0:
        s.sky_model = "NONE"
    elif table_path is not None:
        from .skyfile import write_sky_table
        write_sky_table(table_path, sky.theta_deg, sky.phi_deg, sky.values)
        s.sky_model = "TABLE"
        s.table_path = bpy.path.relpath(str(table_path)) if bpy.data.filepath else str(table_path)
        s.horizontal_illuminance = 0.0
    else:
        s.sky_model = "NONE"
        if warnings is not None:
            warnings.append(f"sky '{description}' has no Blender equivalent here; none set")
    if sun is not None:
        s.use_sun = True
        s.sun_elevation, s.sun_azimuth = float(sun.elevation), float(sun.azimuth)
        s.sun_normal_illuminance = float(sun.normal_illuminance)
    else:
        s.use_sun = False


def import_scene(fx_scene, scene=None, collection=None, table_path=None) -> Imported:
    """Builds `fx_scene` (an fx.Scene, e.g. from fenestra.load_scene) in the Blender scene
    `scene` (default: the current one)."""
    scene = scene or bpy.context.scene
    collection = collection or scene.collection
    out = Imported()
    vertices = np.asarray(fx_scene.vertices, dtype=np.float64)
    triangles = np.asarray(fx_scene.triangles, dtype=np.int64)
    material_ids = np.asarray(fx_scene.material_ids, dtype=np.int64)
    tags = np.asarray(fx_scene.portal_tags, dtype=np.int32)
    fx_materials = fx_scene.materials
    by_key: dict = {}

    for name, first, count in fx_scene.meshes:
        tris = triangles[first:first + count]
        used, local = np.unique(tris.ravel(), return_inverse=True)
        mesh = mesh_from_triangles(name, vertices[used], local.reshape(-1, 3))
        ids = material_ids[first:first + count]
        slots = []
        for mid in ids:
            if int(mid) not in slots:
                slots.append(int(mid))
        for mid in slots:
            m = fx_materials[mid]
            key = _material_key(m)
            if key not in by_key:
                by_key[key] = make_material(m)
                out.materials.append(by_key[key])
            mesh.materials.append(by_key[key])
        if len(slots) > 1:
            index = {mid: i for i, mid in enumerate(slots)}
            mesh.polygons.foreach_set("material_index",
                                      np.array([index[int(m)] for m in ids], dtype=np.int32))
        part_tags = tags[first:first + count]
        if part_tags.any():
            set_portal_tags(mesh, part_tags)
        mesh.update()
        obj = bpy.data.objects.new(name, mesh)
        collection.objects.link(obj)
        out.objects.append(obj)

    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    set_sky_and_sun(fx_scene, scene.world, table_path, out.warnings)
    if fx_scene.camera is not None:
        out.camera = make_camera(fx_scene.camera, scene)
    if fx_scene.sensors is not None and len(fx_scene.sensors):
        out.sensors = make_sensor_grid(fx_scene.sensors, collection)
    if fx_scene.region is not None:
        scene["fenestra_region"] = list(fx_scene.region)  # (x0, y0, x1, y1), for scripts
        if fx_scene.camera is not None:  # what its pixels are of
            scene["fenestra_region_film"] = [fx_scene.camera.width, fx_scene.camera.height]
    scene.render.engine = "FENESTRA"
    return out


def camera_view_in_3d_views(clip_end: float = 1000.0) -> None:
    """Every 3D view of the file looks through the scene camera (solid shading)."""
    for screen in bpy.data.screens:
        for area in screen.areas:
            if area.type != "VIEW_3D":
                continue
            space = area.spaces.active
            space.clip_end = clip_end
            if space.region_3d is not None:
                space.region_3d.view_perspective = "CAMERA"


def write_blend(scene_file, blend_path, *, render: dict | None = None) -> Imported:
    """Builds the scene file in an empty Blender file and saves it (compressed) as
    `blend_path`. `render`: values for scene.fenestra (emission, time_limit, ...). A sky that
    is neither CIE nor uniform is written next to the .blend as <name>_sky.csv."""
    from . import _core
    scene_file = pathlib.Path(scene_file)
    blend_path = pathlib.Path(blend_path).resolve()
    fx_scene = _core.load_scene(str(scene_file))
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.name = blend_path.stem
    table = blend_path.with_name(blend_path.stem + "_sky.csv")
    imported = import_scene(fx_scene, scene, table_path=table)
    for key, value in (render or {}).items():
        setattr(scene.fenestra, key, value)
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    scene.render.filepath = f"/tmp/{blend_path.stem}_"  # -o on the command line overrides
    scene.view_settings.view_transform = "Filmic"
    camera_view_in_3d_views()
    blend_path.parent.mkdir(parents=True, exist_ok=True)
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backup next to it
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path), compress=True, relative_remap=True)
    return imported

"""A small daylit room described once and built twice: in Blender (objects, Principled
materials, world settings, camera, sensor grid) and directly with the Python API. Every
coordinate and colour is a dyadic fraction, exact in Blender's float32, so the two builds are
the same scene bit for bit."""
from __future__ import annotations

import math

import numpy as np

import fenestra as fx
from fenestra.geometry import box, merge, rectangle

WIDTH, HEIGHT = 64, 48
# Looking straight down from under the ceiling: Blender's camera with no rotation (any
# rotation goes through float32 Euler angles and would not be exact).
CAMERA_POSITION = (2.0, 2.0, 2.875)
CAMERA_FORWARD = (0.0, 0.0, -1.0)
CAMERA_UP = (0.0, 1.0, 0.0)  # north at the top of the image
SUN = (40.0, 200.0, 70000.0)  # elevation, azimuth, normal illuminance
SKY = (12, 15000.0)  # CIE type, horizontal illuminance
EMITTER_LUMINANCE = 500.0
# What the add-on renders with unless told otherwise (properties.py).
EMISSION = "portal+adaptive"

# Materials: (kind, parameters); Blender gets the equivalent Principled BSDF.
MATERIALS = {
    "floor": ("diffuse", (0.25, 0.25, 0.25)),
    "ceiling": ("diffuse", (0.75, 0.75, 0.75)),
    "wall_south": ("diffuse", (0.5, 0.5, 0.5)),
    "wall_other": ("diffuse", (0.625, 0.625, 0.5)),
    "glass": ("glass", 1.5),
    "table": ("diffuse", (0.625, 0.5, 0.375)),
    "ground": ("diffuse", (0.25, 0.25, 0.25)),
    "lamp": ("emitter", EMITTER_LUMINANCE),
}


def objects():
    """[(object name, [(material name, vertices, triangles)], portal tag or 0)]."""
    window = (1.0, 0.75, 3.0, 2.25)
    south = rectangle((0, 0, 0), (4, 0, 0), (0, 0, 3), holes=[window])
    others = merge(rectangle((0, 4, 0), (4, 0, 0), (0, 0, 3)),
                   rectangle((0, 0, 0), (0, 4, 0), (0, 0, 3)),
                   rectangle((4, 0, 0), (0, 4, 0), (0, 0, 3)))
    return [
        ("floor", [("floor", *rectangle((0, 0, 0), (4, 0, 0), (0, 4, 0)))], 0),
        ("ceiling", [("ceiling", *rectangle((0, 0, 3), (4, 0, 0), (0, 4, 0)))], 0),
        ("walls", [("wall_south", *south), ("wall_other", *others)], 0),
        ("window", [("glass", *rectangle((1, 0, 0.75), (2, 0, 0), (0, 0, 1.5)))], 1),
        ("table", [("table", *box((1.5, 1.5, 0), (2.5, 2.5, 0.75)))], 0),
        ("ground", [("ground", *rectangle((-6, -6, 0), (16, 0, 0), (0, 16, 0),
                                          holes=[(6, 6, 10, 10)]))], 0),
        ("lamp", [("lamp", *rectangle((1.75, 1.75, 2.96875), (0.5, 0, 0), (0, 0.5, 0)))], 0),
    ]


def sensor_quads():
    """A 3 x 3 grid of 1 m quads at z = 0.75 (the work plane): vertices, quads."""
    xs = np.arange(0.5, 3.51, 1.0)
    vertices = np.array([(x, y, 0.75) for y in xs for x in xs])
    quads = [(j * 4 + i, j * 4 + i + 1, (j + 1) * 4 + i + 1, (j + 1) * 4 + i)
             for j in range(3) for i in range(3)]
    return vertices, quads


def fx_material(name):
    kind, p = MATERIALS[name]
    if kind == "diffuse":
        return fx.Diffuse(p)
    if kind == "glass":
        return fx.Glass(p, 1.0)
    return fx.Emitter(p, 0.0)


def camera_fov() -> float:
    return math.degrees(2.0 * math.atan(36.0 / (2.0 * 18.0)))


def build_fx():
    """(scene, camera, sensors) built with the Python API, in the exporter's mesh order."""
    scene = fx.Scene()
    parts = []
    for name, pieces, tag in objects():
        for index, (material, v, t) in enumerate(pieces):
            part_name = f"{name}:{index}" if len(pieces) > 1 else name
            parts.append((part_name, material, v, t, tag))
    for part_name, material, v, t, tag in sorted(parts, key=lambda p: p[0]):
        scene.add_mesh(v, t, material=fx_material(material),
                       portal=np.full(len(t), tag, dtype=np.int32) if tag else None,
                       name=part_name)
    scene.sky = fx.Sky.cie(SKY[0], SUN[0], SUN[1], horizontal_illuminance=SKY[1])
    scene.sun = fx.Sun(SUN[0], SUN[1], SUN[2], 0.53)
    look_at = tuple(p + f for p, f in zip(CAMERA_POSITION, CAMERA_FORWARD))
    camera = fx.Camera(CAMERA_POSITION, look_at, up=CAMERA_UP, fov=camera_fov(), width=WIDTH,
                       height=HEIGHT)
    v, quads = sensor_quads()
    centres = np.array([v[list(q)].mean(axis=0) for q in quads])
    sensors = fx.Sensors(centres, np.tile([0.0, 0.0, 1.0], (len(quads), 1)))
    return scene, camera, sensors


# -- Blender ----------------------------------------------------------------------------------

def principled(name, kind, p):
    import bpy
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    if kind == "diffuse":
        bsdf.inputs["Base Color"].default_value = (*p, 1.0)
    elif kind == "glass":
        bsdf.inputs["Transmission"].default_value = 1.0
        bsdf.inputs["IOR"].default_value = p
    else:
        bsdf.inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        bsdf.inputs["Emission"].default_value = (1.0, 1.0, 1.0, 1.0)
        bsdf.inputs["Emission Strength"].default_value = 1.0
        mat.fenestra.emission_luminance = p
    return mat


def mesh_object(name, vertices, faces, collection=None):
    import bpy
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], [],
                     [tuple(map(int, f)) for f in faces])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    (collection or bpy.context.scene.collection).objects.link(obj)
    return obj


def set_tags(mesh, values):
    attribute = mesh.attributes.get("fenestra_portal") or \
        mesh.attributes.new("fenestra_portal", "INT", "FACE")
    attribute.data.foreach_set("value", np.asarray(values, dtype=np.int32))


def build_blender(scene=None, *, passes=4, rays_per_pass=1 << 14, threads=2, seed=0):
    """The same room in the current Blender file; returns the scene."""
    import bpy
    scene = scene or bpy.context.scene
    materials = {name: principled(name, *MATERIALS[name]) for name in MATERIALS}
    for name, pieces, tag in objects():
        vertices, faces, slots = [], [], []
        base = 0
        for index, (material, v, t) in enumerate(pieces):
            vertices.extend(v)
            faces.extend(t + base)
            slots.extend([index] * len(t))
            base += len(v)
        obj = mesh_object(name, vertices, faces)
        for material, _v, _t in pieces:
            obj.data.materials.append(materials[material])
        obj.data.polygons.foreach_set("material_index", np.asarray(slots, dtype=np.int32))
        if tag:
            set_tags(obj.data, [tag] * len(faces))
        obj.data.update()

    v, quads = sensor_quads()
    grid = mesh_object("sensors", v, quads)
    grid.fenestra.is_sensor_grid = True

    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 18.0
    cam_data.sensor_width = 36.0
    cam_data.sensor_fit = "AUTO"
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = CAMERA_POSITION
    scene.camera = cam

    world = bpy.data.worlds.new("World")
    scene.world = world
    w = world.fenestra
    w.sky_model = "CIE"
    w.cie_type = SKY[0]
    w.horizontal_illuminance = SKY[1]
    w.use_sun = True
    w.sun_position = "MANUAL"
    w.sun_elevation, w.sun_azimuth, w.sun_normal_illuminance = SUN

    scene.render.engine = "FENESTRA"
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    s = scene.fenestra
    s.time_limit = 0.0
    s.pass_limit = passes
    s.rays_per_pass = rays_per_pass
    s.threads = threads
    s.seed = seed
    return scene

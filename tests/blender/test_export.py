"""Export of a generated scene (depsgraph → fx.Scene), compared array by array with the scene
built directly with the Python API; modifiers, instances and matrices; materials; the sun."""
import math

import numpy as np
import pytest

import scenes

pytestmark = pytest.mark.blender


def corners(scene, name):
    """Triangle corner positions (M, 3, 3) and portal tags of one mesh of an fx.Scene."""
    meshes = {n: (first, count) for n, first, count in scene.meshes}
    first, count = meshes[name]
    tris = scene.triangles[first:first + count]
    return scene.vertices[tris], scene.portal_tags[first:first + count], \
        scene.material_ids[first:first + count]


def material_key(m):
    return (m.kind, tuple(m.reflectance), tuple(m.luminance), m.ior, m.transmissivity)


def export(scene=None):
    import bpy
    from fenestra.export import export_depsgraph
    return export_depsgraph(bpy.context.evaluated_depsgraph_get())


def test_export_matches_python_api(empty_file):
    scenes.build_blender(empty_file)
    exported = export()
    expected, camera, sensors = scenes.build_fx()
    got = exported.scene
    assert [m[0] for m in got.meshes] == [m[0] for m in expected.meshes]
    assert got.triangle_count == expected.triangle_count
    for name, _first, _count in expected.meshes:
        c_got, p_got, m_got = corners(got, name)
        c_exp, p_exp, m_exp = corners(expected, name)
        np.testing.assert_array_equal(c_got, c_exp, err_msg=name)
        np.testing.assert_array_equal(p_got, p_exp, err_msg=name)
        assert material_key(got.materials[m_got[0]]) == material_key(expected.materials[m_exp[0]])
    assert [material_key(m) for m in got.materials] == [material_key(m) for m in expected.materials]
    np.testing.assert_array_equal(got.material_ids, expected.material_ids)
    np.testing.assert_array_equal(got.portal_tags, expected.portal_tags)
    np.testing.assert_array_equal(got.triangles, expected.triangles)
    np.testing.assert_array_equal(got.vertices, expected.vertices)
    # sky and sun
    assert repr(got.sky) == repr(expected.sky)
    np.testing.assert_array_equal(got.sky.values, expected.sky.values)
    assert (got.sun.elevation, got.sun.azimuth, got.sun.normal_illuminance,
            got.sun.angular_diameter) == (expected.sun.elevation, expected.sun.azimuth,
                                          expected.sun.normal_illuminance,
                                          expected.sun.angular_diameter)
    # camera and sensors
    c = exported.camera
    assert (c.position, c.look_at, c.up, c.fov, c.width, c.height) == \
        (camera.position, camera.look_at, camera.up, camera.fov, camera.width, camera.height)
    np.testing.assert_array_equal(exported.sensors.points, sensors.points)
    np.testing.assert_array_equal(exported.sensors.normals, sensors.normals)
    assert [(g.object_name, g.start, g.count) for g in exported.sensor_groups] == \
        [("sensors", 0, 9)]
    assert exported.warnings == []


def test_modifiers_instances_and_matrices(empty_file):
    import bpy
    from scenes import mesh_object
    quad = mesh_object("quad", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)])
    array = quad.modifiers.new("array", "ARRAY")
    array.count = 3
    array.relative_offset_displace = (2.0, 0.0, 0.0)  # copies at x = 0, 2, 4
    quad.location = (0.0, 0.0, 1.0)
    quad.scale = (1.0, 2.0, 1.0)
    # a collection instanced twice by empties
    collection = bpy.data.collections.new("furniture")
    mesh_object("tri", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], collection=collection)
    for i, x in enumerate((10.0, 20.0)):
        empty = bpy.data.objects.new(f"inst{i}", None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = collection
        empty.location = (x, 0.0, 0.0)
        empty.rotation_euler = (0.0, 0.0, math.pi / 2)
        bpy.context.scene.collection.objects.link(empty)
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    bpy.context.scene.world = bpy.data.worlds.new("w")
    bpy.context.scene.world.fenestra.sun_position = "MANUAL"
    exported = export()
    names = [m[0] for m in exported.scene.meshes]
    assert names == ["inst0/tri[0]", "inst1/tri[0]", "quad"]
    c, _tags, _mats = corners(exported.scene, "quad")
    assert c.shape == (6, 3, 3)  # 3 quads, 2 triangles each
    assert np.allclose(sorted(set(np.round(c[..., 0].ravel(), 6))), [0, 1, 2, 3, 4, 5])
    assert np.allclose(c[..., 1].max(), 2.0) and np.allclose(c[..., 2], 1.0)
    for name, x in (("inst0/tri[0]", 10.0), ("inst1/tri[0]", 20.0)):
        c, _t, _m = corners(exported.scene, name)
        # rotated 90 degrees about z: (1, 0, 0) -> (0, 1, 0), (0, 1, 0) -> (-1, 0, 0)
        np.testing.assert_allclose(c[0], [[x, 0, 0], [x, 1, 0], [x - 1, 0, 0]], atol=1e-6)
    assert exported.scene.sun is None or exported.scene.sun.elevation == 45.0


def test_material_mapping_and_reports(empty_file):
    import bpy
    from fenestra.export.material import MaterialConverter
    warnings = []
    convert = MaterialConverter(warnings.append).convert
    assert convert(None).kind == "diffuse"

    def principled(name, **inputs):
        m = bpy.data.materials.new(name)
        m.use_nodes = True
        bsdf = m.node_tree.nodes["Principled BSDF"]
        for k, v in inputs.items():
            bsdf.inputs[k].default_value = v
        return m

    red = convert(principled("red", **{"Base Color": (0.5, 0.25, 0.125, 1)}))
    assert red.kind == "diffuse" and tuple(red.reflectance) == (0.5, 0.25, 0.125)
    glass = convert(principled("glass", Transmission=0.75, IOR=1.25))
    assert glass.kind == "glass" and glass.ior == 1.25 and glass.transmissivity == 1.0
    assert convert(principled("frosted", Transmission=0.25)).kind == "diffuse"
    lamp = principled("lamp", Emission=(1, 0.5, 0.25, 1), **{"Emission Strength": 2.0})
    lamp.fenestra.emission_luminance = 100.0
    e = convert(lamp)
    assert e.kind == "emitter" and tuple(e.luminance) == (200.0, 100.0, 50.0)
    # the Fenestra panel overrides
    over = principled("override", **{"Base Color": (0.5, 0.5, 0.5, 1)})
    over.fenestra.use_reflectance = True
    over.fenestra.reflectance = (0.125, 0.25, 0.5)
    assert tuple(convert(over).reflectance) == (0.125, 0.25, 0.5)
    black = principled("black")
    black.fenestra.type = "BLACK"
    assert convert(black).kind == "black"
    pane = principled("pane")
    pane.fenestra.type = "GLASS"
    pane.fenestra.ior = 1.5
    pane.fenestra.transmissivity = 0.96
    g = convert(pane)
    assert g.kind == "glass" and g.ior == 1.5 and abs(g.transmissivity - 0.96) < 1e-6
    assert warnings == []
    # unsupported set-ups: reported once per material
    mix = bpy.data.materials.new("mix")
    mix.use_nodes = True
    tree = mix.node_tree
    node = tree.nodes.new("ShaderNodeMixShader")
    tree.links.new(node.outputs[0], tree.nodes["Material Output"].inputs["Surface"])
    textured = principled("textured")
    tex = textured.node_tree.nodes.new("ShaderNodeTexChecker")
    textured.node_tree.links.new(tex.outputs["Color"],
                                 textured.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    for _ in range(3):
        assert convert(mix).kind == "diffuse"
        convert(textured)
    assert len(warnings) == 2, warnings
    assert "'mix'" in warnings[0] and "Mix Shader" in warnings[0]
    assert "'textured'" in warnings[1] and "Base Color" in warnings[1]


def test_unsupported_material_reported_in_render(empty_file, capfd):
    import bpy
    scenes.build_blender(empty_file, passes=1)
    floor = bpy.data.objects["floor"].data.materials[0]
    floor.node_tree.links.new(floor.node_tree.nodes.new("ShaderNodeTexNoise").outputs[1],
                              floor.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    bpy.ops.render.render()
    out = capfd.readouterr().out
    assert out.count("material 'floor'") == 1, out


def test_sun_from_lamp(empty_file):
    import bpy
    from mathutils import Euler
    from fenestra.export.sun import sun_spec
    scenes.build_blender(empty_file)
    world = bpy.context.scene.world.fenestra
    world.sun_position = "LAMP"
    light = bpy.data.lights.new("sun", "SUN")
    light.fenestra.normal_illuminance = 50000.0
    lamp = bpy.data.objects.new("sun", light)
    bpy.context.scene.collection.objects.link(lamp)
    # Tilting the lamp 60 degrees about x turns its +Z to (0, -sin 60, cos 60): toward the sun
    # at 30 degrees elevation in the south (azimuth 180). Turning that 45 degrees
    # counter-clockwise about z (seen from above) brings the sun to the south-east (135).
    lamp.rotation_euler = Euler((math.radians(60.0), 0.0, math.radians(45.0)))
    bpy.context.view_layer.update()
    spec = sun_spec(world, bpy.context.evaluated_depsgraph_get(), print)
    direction = np.array(lamp.matrix_world.col[2][:3])  # +Z: toward the sun
    assert abs(spec.elevation - 30.0) < 1e-4
    assert abs(spec.azimuth - 135.0) < 1e-4
    assert direction[0] > 0 and direction[1] < 0  # east and south
    assert abs(spec.angular_diameter - math.degrees(light.angle)) < 1e-9
    exported = export()
    assert abs(exported.scene.sun.elevation - 30.0) < 1e-4
    assert exported.scene.sun.normal_illuminance == 50000.0
    assert "Sky(CIE type 12, sun 30" in repr(exported.scene.sky)


@pytest.mark.parametrize("use_sun, sky_model, expected", [
    (True, "CIE", "no Sun lamp in the scene: no direct sun; the CIE sky uses the manual sun "
                  "elevation and azimuth"),
    (True, "UNIFORM", "no Sun lamp in the scene: no direct sun"),
    (False, "CIE", "no Sun lamp in the scene: the CIE sky uses the manual sun elevation and "
                   "azimuth"),
    (False, "UNIFORM", None)])
@pytest.mark.parametrize("cie_type", [12, 16])
def test_a_missing_sun_lamp_is_reported_where_the_sun_matters(empty_file, use_sun, sky_model,
                                                              expected, cie_type):
    import bpy
    from fenestra.export.sun import sun_spec
    scenes.build_blender(empty_file)
    world = bpy.context.scene.world.fenestra
    world.sun_position, world.use_sun, world.sky_model = "LAMP", use_sun, sky_model
    world.cie_type = cie_type
    if cie_type == 16 and expected:  # the overcast sky is the same wherever the sun is
        expected = "no Sun lamp in the scene: no direct sun" if use_sun else None
    warnings = []
    spec = sun_spec(world, bpy.context.evaluated_depsgraph_get(), warnings.append)
    assert spec.normal_illuminance == 0.0
    assert warnings == ([expected] if expected else []), warnings


def test_sun_from_place_and_time(empty_file):
    import bpy
    from fenestra import solar
    scenes.build_blender(empty_file)
    w = bpy.context.scene.world.fenestra
    w.sun_position = "LOCATION"
    w.latitude, w.longitude = 39.742476, -105.1786
    w.year, w.month, w.day, w.time, w.utc_offset = 2003, 10, 17, 12.508333, -7.0
    exported = export()
    expected = solar.solar_position(w.latitude, w.longitude, 2003, 10, 17, w.time, -7.0)
    assert abs(exported.scene.sun.elevation - expected.elevation) < 1e-9
    assert abs(exported.scene.sun.azimuth - expected.azimuth) < 1e-9
    w.day = 31
    w.month = 11
    with pytest.raises(ValueError, match="does not exist"):
        export()


def test_sky_models(empty_file, tmp_path):
    import bpy
    from fenestra.skyfile import write_sky_table
    scenes.build_blender(empty_file)
    w = bpy.context.scene.world.fenestra
    w.sky_model = "UNIFORM"
    w.horizontal_illuminance = 10000.0
    sky = export().scene.sky
    assert abs(sky.horizontal_illuminance - 10000.0) / 10000.0 < 1e-3
    assert abs(sky.luminance((0, 0, 1)) - 10000.0 / math.pi) < 1e-6
    theta, phi = np.array([0.0, 45.0, 90.0]), np.array([0.0, 90.0, 180.0, 270.0])
    values = np.outer([3.0, 2.0, 1.0], [1.0, 1.0, 1.0, 1.0]) * 1000.0
    path = tmp_path / "sky.csv"
    write_sky_table(path, theta, phi, values)
    w.sky_model = "TABLE"
    w.table_path = str(path)
    w.horizontal_illuminance = 0.0  # keep the file's values
    sky = export().scene.sky
    assert abs(sky.luminance((0, 0, 1)) - 3000.0) < 1e-6
    w.horizontal_illuminance = 12000.0  # rescaled
    sky = export().scene.sky
    assert abs(sky.horizontal_illuminance - 12000.0) < 1e-6 * 12000.0
    w.sky_model = "NONE"
    assert export().scene.sky is None

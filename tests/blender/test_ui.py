"""The panels and menus draw without errors and only name properties and operators that exist
(drawn into a recording layout: there is no window headless)."""
import pytest

import scenes

pytestmark = pytest.mark.blender


class Layout:
    """Records prop/operator/label calls and checks their targets exist."""

    def __init__(self, log):
        self.log = log
        self.use_property_split = self.use_property_decorate = self.active = True

    def _child(self, *_a, **_k):
        return Layout(self.log)

    row = column = box = split = _child

    def prop(self, data, name, **_k):
        assert name in data.bl_rna.properties, f"{data.bl_rna.identifier} has no '{name}'"
        self.log.append(("prop", name))

    def operator(self, idname, **_k):
        import bpy
        module, op = idname.split(".")
        assert hasattr(bpy.types, f"{module.upper()}_OT_{op}"), idname
        self.log.append(("operator", idname))
        return _Props()

    def label(self, text="", **_k):
        self.log.append(("label", text))

    def menu(self, idname, **_k):
        self.log.append(("menu", idname))

    def separator(self, **_k):
        pass


class _Props:
    def __setattr__(self, name, value):
        pass


class Context:
    def __init__(self, **kw):
        import bpy
        self.engine = "FENESTRA"
        self.scene = bpy.context.scene
        self.window_manager = bpy.context.window_manager
        self.mode = "OBJECT"
        self.__dict__.update(kw)


def draw(panel, context):
    log = []
    fake = type("Fake", (), {"layout": Layout(log)})()
    if hasattr(panel, "draw_header"):
        panel.draw_header(fake, context)
    panel.draw(fake, context)
    return log


def test_panels_draw(empty_file):
    import bpy
    from fenestra import ui
    scenes.build_blender(empty_file)
    world = empty_file.world
    floor = bpy.data.objects["floor"]
    grid = bpy.data.objects["sensors"]
    sun = bpy.data.lights.new("sun", "SUN")
    point = bpy.data.lights.new("point", "POINT")
    material = floor.data.materials[0]
    context = Context(world=world, material=material, light=sun, object=grid, active_object=floor)
    for panel in ui.classes:
        if issubclass(panel, bpy.types.Panel):
            if hasattr(panel, "poll"):
                assert panel.poll(context), panel
            draw(panel, context)
    assert ("prop", "viewport_display") in draw(ui.RENDER_PT_fenestra_viewport, context)
    for sky in ("CIE", "UNIFORM", "TABLE", "NONE"):
        world.fenestra.sky_model = sky
        draw(ui.WORLD_PT_fenestra_sky, context)
    for position in ("LAMP", "MANUAL", "LOCATION"):
        world.fenestra.sun_position = position
        draw(ui.WORLD_PT_fenestra_sun, context)
    assert any(kind == "label" and "azimuth" in text
               for kind, text in draw(ui.WORLD_PT_fenestra_sun, context))
    for kind in ("AUTO", "DIFFUSE", "BLACK", "GLASS", "EMITTER"):
        material.fenestra.type = kind
        draw(ui.MATERIAL_PT_fenestra, context)
    draw(ui.DATA_PT_fenestra_light, Context(light=point))
    edit = Context(mode="EDIT_MESH", active_object=floor)
    log = draw(ui.VIEW3D_PT_fenestra_tags, edit)
    assert ("operator", "fenestra.tag_faces") in log
    assert any(kind == "label" and text.startswith("Window:") for kind, text in log)
    log = []
    ui.VIEW3D_MT_fenestra_tag.draw(type("Fake", (), {"layout": Layout(log)})(), edit)
    assert log.count(("operator", "fenestra.tag_faces")) == 4


class MenuLayout:
    """Records the operators (with the properties set on them) and sub-menus a menu draws;
    any other layout call (Blender's own menus use many) returns a child layout."""

    def __init__(self, log):
        self.log = log

    def operator(self, idname, **_k):
        props = {}
        self.log.append(("operator", idname, props))
        return type("Props", (), {"__setattr__": lambda _s, k, v: props.__setitem__(k, v)})()

    def menu(self, idname, **_k):
        self.log.append(("menu", idname, {}))

    def __getattr__(self, _name):
        return lambda *_a, **_k: MenuLayout(self.log)


def draw_menu(menu, context):
    """The menu as Blender draws it: its own draw and every function appended to it (a
    failing function is printed and skipped, so the log shows what was drawn)."""
    log = []
    menu.draw(type("Fake", (), {"layout": MenuLayout(log), "bl_idname": menu.__name__})(),
              context)
    return log


def test_face_context_menu_offers_the_tag_operators(empty_file):
    """Right-click in Edit Mode, face select: the context menu (and the Face menu) end with
    the Fenestra Tag sub-menu, whose entries tag the selection as window, door, opening or
    clear it."""
    import bpy
    from fenestra import ui
    obj = scenes.mesh_object("grid", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)])
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        bpy.ops.mesh.select_mode(type="FACE")
        assert tuple(bpy.context.tool_settings.mesh_select_mode) == (False, False, True)
        for name in ("VIEW3D_MT_edit_mesh_context_menu", "VIEW3D_MT_edit_mesh_faces"):
            menu = getattr(bpy.types, name)
            assert ui._menu_entry in menu._dyn_ui_initialize()
            log = draw_menu(menu, bpy.context)
            assert log[-1] == ("menu", "VIEW3D_MT_fenestra_tag", {}), name
            assert any(kind == "operator" and op.startswith("mesh.") for kind, op, _p in log)
        tags = draw_menu(ui.VIEW3D_MT_fenestra_tag, bpy.context)
        assert [(op, props["kind"]) for _kind, op, props in tags] == \
            [("fenestra.tag_faces", kind) for kind in ("WINDOW", "DOOR", "OPENING", "NONE")]
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
    log = []
    ui._menu_entry(type("Fake", (), {"layout": MenuLayout(log)})(), bpy.context)
    assert log == []  # nothing outside Edit Mode


def test_panels_hidden_for_other_engines(empty_file):
    from fenestra import ui
    context = Context(engine="BLENDER_EEVEE", world=None, material=None)
    assert not ui.RENDER_PT_fenestra_sampling.poll(context)


def test_builtin_panels_opt_in(addon):
    import bpy
    assert "FENESTRA" in bpy.types.RENDER_PT_format.COMPAT_ENGINES
    assert "FENESTRA" in bpy.types.DATA_PT_camera.COMPAT_ENGINES or \
        "FENESTRA" in bpy.types.DATA_PT_lens.COMPAT_ENGINES
    assert "FENESTRA" in bpy.types.EEVEE_MATERIAL_PT_surface.COMPAT_ENGINES

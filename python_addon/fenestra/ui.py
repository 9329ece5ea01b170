"""Panels and menus, following Blender's own layout (property split, sub-panels)."""
from __future__ import annotations

import bpy

from .operators import KIND_NAME, portal_counts
from .properties import LUX_ATTRIBUTE

ENGINE = "FENESTRA"
KINDS = (("WINDOW", "Window", "MESH_PLANE"), ("DOOR", "Door", "MESH_GRID"),
         ("OPENING", "Opening", "MOD_SOLIDIFY"), ("NONE", "Clear", "X"))


def _split(layout):
    """A panel's layout with Blender's property split, as the built-in panels use."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


class _EnginePanel:
    """A properties-editor panel shown for the Fenestra engine (as Cycles' ButtonsPanel)."""
    COMPAT_ENGINES = {ENGINE}
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES

    def split_layout(self):
        """The panel's layout with Blender's property split, as the built-in panels use."""
        layout = _split(self.layout)
        return layout


# -- render properties ------------------------------------------------------------------------

class RENDER_PT_fenestra_sampling(_EnginePanel, bpy.types.Panel):
    bl_label = "Sampling"
    bl_context = "render"

    def draw(self, context):
        s = context.scene.fenestra
        layout = _split(self.layout)
        col = layout.column(align=True)
        col.prop(s, "time_limit")
        col.prop(s, "pass_limit")
        col = layout.column()
        col.prop(s, "rays_per_pass")
        col.prop(s, "seed")
        col.prop(s, "threads")


class RENDER_PT_fenestra_viewport(_EnginePanel, bpy.types.Panel):
    bl_label = "Viewport"
    bl_parent_id = "RENDER_PT_fenestra_sampling"
    bl_context = "render"

    def draw(self, context):
        s = context.scene.fenestra
        layout = _split(self.layout)
        col = layout.column(align=True)
        col.prop(s, "viewport_pass_limit", text="Pass Limit")
        col.prop(s, "viewport_time_limit", text="Time Limit")
        layout.prop(s, "viewport_pixel_size")
        layout.prop(s, "viewport_display")


class RENDER_PT_fenestra_emission(_EnginePanel, bpy.types.Panel):
    bl_label = "Emission"
    bl_context = "render"

    def draw(self, context):
        s = context.scene.fenestra
        layout = _split(self.layout)
        layout.prop(s, "emission")
        row = layout.row(heading="Defensive")
        row.prop(s, "use_defensive", text="")
        sub = row.row()
        sub.active = s.use_defensive
        sub.prop(s, "defensive", text="")
        layout.prop(s, "guiding")
        layout.prop(s, "learned_roulette")
        layout.prop(s, "aim_at_glass")
        col = layout.column()
        col.prop(s, "sky_samples")
        col.prop(s, "direct_passes")


class RENDER_PT_fenestra_film(_EnginePanel, bpy.types.Panel):
    bl_label = "Film"
    bl_context = "render"

    def draw(self, context):
        s = context.scene.fenestra
        layout = _split(self.layout)
        layout.prop(s, "use_auto_exposure")
        sub = layout.column()
        sub.active = not s.use_auto_exposure
        sub.prop(s, "exposure")
        layout.label(text="Passes: Luminance (cd/m²) and Noise; enable them in a "
                          "multilayer EXR", icon="INFO")


# -- world ------------------------------------------------------------------------------------

class WORLD_PT_fenestra_sky(_EnginePanel, bpy.types.Panel):
    bl_label = "Sky"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.world is not None

    def draw(self, context):
        s = context.world.fenestra
        layout = _split(self.layout)
        layout.prop(s, "sky_model")
        if s.sky_model == "CIE":
            layout.prop(s, "cie_type")
        elif s.sky_model == "TABLE":
            layout.prop(s, "table_path")
        if s.sky_model != "NONE":
            layout.prop(s, "horizontal_illuminance", text="Horizontal Illuminance (lx)")


class WORLD_PT_fenestra_sun(_EnginePanel, bpy.types.Panel):
    bl_label = "Sun"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.world is not None

    def draw_header(self, context):
        self.layout.prop(context.world.fenestra, "use_sun", text="")

    def draw(self, context):
        s = context.world.fenestra
        layout = _split(self.layout)
        layout.prop(s, "sun_position")
        if s.sun_position == "LAMP":
            layout.prop(s, "sun_object")
            layout.label(text="Normal illuminance: on the lamp's Fenestra panel", icon="INFO")
            return
        if s.sun_position == "LOCATION":
            col = layout.column(align=True)
            col.prop(s, "latitude")
            col.prop(s, "longitude")
            col = layout.column(align=True)
            col.prop(s, "year")
            col.prop(s, "month")
            col.prop(s, "day")
            col = layout.column(align=True)
            col.prop(s, "time")
            col.prop(s, "utc_offset")
            layout.prop(s, "use_refraction")
            try:
                from .solar import solar_position
                p = solar_position(s.latitude, s.longitude, s.year, s.month, s.day, s.time,
                                   s.utc_offset, s.use_refraction)
                layout.label(text=f"Sun at {p.elevation:.2f}° elevation, {p.azimuth:.2f}° "
                                  f"azimuth")
            except ValueError as error:
                layout.label(text=str(error), icon="ERROR")
        else:
            col = layout.column(align=True)
            col.prop(s, "sun_elevation")
            col.prop(s, "sun_azimuth")
        layout.prop(s, "sun_normal_illuminance", text="Normal Illuminance (lx)")


# -- material, light, object ------------------------------------------------------------------

class MATERIAL_PT_fenestra(_EnginePanel, bpy.types.Panel):
    bl_label = "Fenestra"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.material is not None

    def draw(self, context):
        s = context.material.fenestra
        layout = _split(self.layout)
        layout.prop(s, "type")
        if s.type in {"AUTO", "DIFFUSE", "EMITTER"}:
            row = layout.row(heading="Reflectance")
            row.prop(s, "use_reflectance", text="")
            sub = row.row()
            sub.active = s.use_reflectance
            sub.prop(s, "reflectance", text="")
        if s.type in {"AUTO", "GLASS"}:
            col = layout.column()
            if s.type == "GLASS":
                col.prop(s, "ior")
            col.prop(s, "transmissivity")
        if s.type in {"AUTO", "EMITTER"}:
            layout.prop(s, "emission_luminance", text="Emission (cd/m²)")


class DATA_PT_fenestra_light(_EnginePanel, bpy.types.Panel):
    bl_label = "Fenestra"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and isinstance(context.light, bpy.types.Light)

    def draw(self, context):
        light = context.light
        layout = _split(self.layout)
        if light.type != "SUN":
            layout.label(text="Only Sun lamps are used (for the sun's direction)", icon="INFO")
            return
        layout.prop(light.fenestra, "normal_illuminance", text="Normal Illuminance (lx)")
        layout.prop(light, "angle", text="Angular Diameter")


class OBJECT_PT_fenestra(_EnginePanel, bpy.types.Panel):
    bl_label = "Fenestra"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return (super().poll(context) and context.object is not None
                and context.object.type == "MESH")

    def draw(self, context):
        obj = context.object
        layout = _split(self.layout)
        layout.prop(obj.fenestra, "is_sensor_grid")
        if obj.fenestra.is_sensor_grid:
            attribute = obj.data.attributes.get(LUX_ATTRIBUTE)
            if attribute is not None and len(attribute.data):
                import numpy as np
                lux = np.empty(len(attribute.data), dtype=np.float32)
                attribute.data.foreach_get("value", lux)
                layout.label(text=f"{len(lux)} sensors: {lux.min():.4g} to {lux.max():.4g} lx, "
                                  f"mean {lux.mean():.4g} lx")
            else:
                layout.label(text=f"{len(obj.data.polygons)} sensors (one per face); no result yet")
            layout.operator("fenestra.export_sensor_csv", icon="EXPORT")


# -- 3D view: tagging -------------------------------------------------------------------------

def draw_tag_buttons(layout) -> None:
    for ident, label, icon in KINDS:
        layout.operator("fenestra.tag_faces", text=label if ident != "NONE" else "Clear Tag",
                        icon=icon).kind = ident


class VIEW3D_PT_fenestra_tags(bpy.types.Panel):
    bl_label = "Openings"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Fenestra"

    def draw(self, context):
        layout = self.layout
        layout.prop(context.window_manager, "fenestra_show_tags", text="Show Tag Overlay")
        layout.prop(context.window_manager, "fenestra_show_lux", text="Show Illuminance")
        obj = context.active_object
        if context.mode == "EDIT_MESH":
            col = layout.column(align=True)
            col.label(text="Tag selected faces:")
            draw_tag_buttons(col)
            row = layout.row(align=True)
            row.label(text="Select:")
            for ident, label, _icon in KINDS[:3]:
                row.operator("fenestra.select_tagged", text=label).kind = ident
        else:
            layout.label(text="Tag faces in Edit Mode", icon="INFO")
        if obj is not None and obj.type == "MESH":
            counts = portal_counts(obj)
            box = layout.box()
            box.label(text=f"{obj.name}:")
            for value in (1, 2, 3):
                box.label(text=f"{KIND_NAME[value]}: {counts[value]} faces")
        layout.operator("fenestra.export_scene", icon="EXPORT")


class VIEW3D_MT_fenestra_tag(bpy.types.Menu):
    bl_label = "Fenestra Tag"
    bl_idname = "VIEW3D_MT_fenestra_tag"

    def draw(self, _context):
        draw_tag_buttons(self.layout)


def _menu_entry(self, context):
    if context.mode == "EDIT_MESH":
        self.layout.separator()
        self.layout.menu(VIEW3D_MT_fenestra_tag.bl_idname)


def _export_menu_entry(self, _context):
    self.layout.operator("fenestra.export_scene", text="Fenestra Scene (.fenestra.json)")


def _import_menu_entry(self, _context):
    self.layout.operator("fenestra.import_scene", text="Fenestra Scene (.fenestra.json)")


classes = (RENDER_PT_fenestra_sampling, RENDER_PT_fenestra_viewport, RENDER_PT_fenestra_emission,
           RENDER_PT_fenestra_film,
           WORLD_PT_fenestra_sky, WORLD_PT_fenestra_sun, MATERIAL_PT_fenestra,
           DATA_PT_fenestra_light, OBJECT_PT_fenestra, VIEW3D_PT_fenestra_tags,
           VIEW3D_MT_fenestra_tag)

_menus = ("VIEW3D_MT_edit_mesh_faces", "VIEW3D_MT_edit_mesh_context_menu")


def register() -> None:
    for cls in classes:
        bpy.utils.register_class(cls)
    for name in _menus:
        menu = getattr(bpy.types, name, None)
        if menu is not None:
            menu.append(_menu_entry)
    bpy.types.TOPBAR_MT_file_export.append(_export_menu_entry)
    bpy.types.TOPBAR_MT_file_import.append(_import_menu_entry)


def unregister() -> None:
    bpy.types.TOPBAR_MT_file_import.remove(_import_menu_entry)
    bpy.types.TOPBAR_MT_file_export.remove(_export_menu_entry)
    for name in _menus:
        menu = getattr(bpy.types, name, None)
        if menu is not None:
            menu.remove(_menu_entry)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)

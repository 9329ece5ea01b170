"""Operators: face tagging (Edit Mode), scene export, sensor CSV export."""
from __future__ import annotations

import csv

import bmesh
import bpy
import numpy as np
from bpy.props import EnumProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import caches
from .properties import LUX_ATTRIBUTE, PORTAL_ATTRIBUTE, PORTAL_KINDS

KIND_ITEMS = [(ident, name, desc, value) for ident, name, desc, value in PORTAL_KINDS]
KIND_VALUE = {ident: value for ident, _n, _d, value in PORTAL_KINDS}
KIND_NAME = {value: name for _i, name, _d, value in PORTAL_KINDS}


_counts = caches.new_cache()  # (mesh, edit mode, faces) -> portal_counts: the panel redraws often


def portal_counts(obj) -> dict[int, int]:
    """Faces per tag value (0..3) of a mesh object, in Object or Edit Mode."""
    if obj is None or obj.type != "MESH":
        return {value: 0 for value in KIND_NAME}
    mesh = obj.data
    editing = obj.mode == "EDIT"
    faces = len(bmesh.from_edit_mesh(mesh).faces) if editing else len(mesh.polygons)
    key = (mesh.name_full, editing, faces)
    if key not in _counts:
        _counts[key] = _count_tags(obj)
    return dict(_counts[key])


def _count_tags(obj) -> dict[int, int]:
    counts = {value: 0 for value in KIND_NAME}
    mesh = obj.data
    if obj.mode == "EDIT":
        bm = bmesh.from_edit_mesh(mesh)
        layer = bm.faces.layers.int.get(PORTAL_ATTRIBUTE)
        if layer is None:
            counts[0] = len(bm.faces)
            return counts
        values = np.fromiter((f[layer] for f in bm.faces), dtype=np.int64, count=len(bm.faces))
    else:
        attribute = mesh.attributes.get(PORTAL_ATTRIBUTE)
        if attribute is None or attribute.domain != "FACE" or attribute.data_type != "INT":
            counts[0] = len(mesh.polygons)
            return counts
        values = np.empty(len(mesh.polygons), dtype=np.int32)
        attribute.data.foreach_get("value", values)
    for value, n in zip(*np.unique(values, return_counts=True)):
        counts[int(value)] = int(n)
    return counts


def _edit_meshes(context):
    objects = getattr(context, "objects_in_mode_unique_data", None) or [context.edit_object]
    return [o for o in objects if o is not None and o.type == "MESH"]


class FENESTRA_OT_tag_faces(bpy.types.Operator):
    """Mark the selected faces as window, door or opening, or clear their tag"""
    bl_idname = "fenestra.tag_faces"
    bl_label = "Tag Faces"
    bl_options = {"REGISTER", "UNDO"}

    kind: EnumProperty(name="Kind", items=KIND_ITEMS, default="WINDOW")

    @classmethod
    def poll(cls, context):
        return context.mode == "EDIT_MESH"

    @classmethod
    def description(cls, _context, properties):
        if properties.kind == "NONE":
            return "Clear the Fenestra tag of the selected faces"
        return f"Mark the selected faces as {properties.kind.lower()} (fenestra_portal = " \
               f"{KIND_VALUE[properties.kind]})"

    def execute(self, context):
        value = KIND_VALUE[self.kind]
        tagged = 0
        for obj in _edit_meshes(context):
            mesh = obj.data
            bm = bmesh.from_edit_mesh(mesh)
            layer = bm.faces.layers.int.get(PORTAL_ATTRIBUTE)
            if layer is None:
                layer = bm.faces.layers.int.new(PORTAL_ATTRIBUTE)
            for face in bm.faces:
                if face.select:
                    face[layer] = value
                    tagged += 1
            bmesh.update_edit_mesh(mesh, loop_triangles=False, destructive=False)
        caches.clear_all()  # before the depsgraph reports it: a script may read counts now
        if tagged == 0:
            self.report({"WARNING"}, "No faces selected")
            return {"CANCELLED"}
        what = "cleared" if value == 0 else f"tagged {KIND_NAME[value].lower()}"
        self.report({"INFO"}, f"{tagged} faces {what}")
        return {"FINISHED"}


class FENESTRA_OT_select_tagged(bpy.types.Operator):
    """Select the faces with the given Fenestra tag (added to the selection)"""
    bl_idname = "fenestra.select_tagged"
    bl_label = "Select Tagged Faces"
    bl_options = {"REGISTER", "UNDO"}

    kind: EnumProperty(name="Kind", items=KIND_ITEMS, default="WINDOW")

    @classmethod
    def poll(cls, context):
        return context.mode == "EDIT_MESH"

    def execute(self, context):
        value = KIND_VALUE[self.kind]
        for obj in _edit_meshes(context):
            bm = bmesh.from_edit_mesh(obj.data)
            layer = bm.faces.layers.int.get(PORTAL_ATTRIBUTE)
            if layer is None:
                continue
            for face in bm.faces:
                if face[layer] == value:
                    face.select_set(True)
            bm.select_flush_mode()
            bmesh.update_edit_mesh(obj.data, loop_triangles=False, destructive=False)
        return {"FINISHED"}


def _keep_measurement_region(scene, exported) -> None:
    """Gives the exported scene the measurement region an imported scene file had
    (scene["fenestra_region"], in pixels of the film scene["fenestra_region_film"]). Without
    a camera, or with another film size (the same pixels would be another part of the view),
    it is left out, with a warning."""
    region = scene.get("fenestra_region")
    if region is None:
        return
    film = scene.get("fenestra_region_film")
    camera = exported.camera
    if camera is None:
        problem = "the scene has no camera"
    elif film is not None and list(film) != [camera.width, camera.height]:
        problem = (f"it was set on a {film[0]} x {film[1]} film, and the camera's is "
                   f"{camera.width} x {camera.height}")
    else:
        try:
            exported.scene.region = tuple(int(v) for v in region)
            return
        except (TypeError, ValueError) as error:
            problem = str(error)
    exported.warnings.append(f"scene['fenestra_region'] left out: {problem}")


class FENESTRA_OT_export_scene(bpy.types.Operator, ExportHelper):
    """Write the scene as a Fenestra scene file (JSON plus .bin), with camera and sensors"""
    bl_idname = "fenestra.export_scene"
    bl_label = "Export Fenestra Scene"
    bl_options = {"REGISTER"}

    filename_ext = ".fenestra.json"
    filter_glob: StringProperty(default="*.fenestra.json", options={"HIDDEN"})

    def execute(self, context):
        from .export import export_depsgraph
        depsgraph = context.evaluated_depsgraph_get()
        try:
            exported = export_depsgraph(depsgraph, camera_required=False,
                                        skip_hidden_render=True)
            if exported.camera is not None:
                exported.scene.camera = exported.camera
            if exported.sensors is not None:
                exported.scene.sensors = exported.sensors
            _keep_measurement_region(context.scene, exported)
            exported.scene.save(bpy.path.abspath(self.filepath))
        except (ValueError, RuntimeError, OSError) as error:
            self.report({"ERROR"}, f"Fenestra: {error}")
            return {"CANCELLED"}
        for message in exported.warnings:
            self.report({"WARNING"}, f"Fenestra: {message}")
        self.report({"INFO"}, f"Wrote {self.filepath} ({exported.triangle_count} triangles, "
                              f"{exported.seconds:.2f} s)")
        return {"FINISHED"}


class FENESTRA_OT_import_scene(bpy.types.Operator):
    """Build a Fenestra scene file (.fenestra.json) in the current scene: one object per mesh,
    materials, portal tags, camera, sky and sun, sensors"""
    bl_idname = "fenestra.import_scene"
    bl_label = "Import Fenestra Scene"
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(subtype="FILE_PATH")
    filter_glob: StringProperty(default="*.fenestra.json", options={"HIDDEN"})

    def invoke(self, context, _event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        import pathlib

        from . import _core
        from .importer import import_scene
        path = pathlib.Path(bpy.path.abspath(self.filepath))
        try:
            fx_scene = _core.load_scene(str(path))
            imported = import_scene(fx_scene, context.scene,
                                    table_path=path.with_name(path.name.split(".")[0] +
                                                              "_sky.csv"))
        except (ValueError, RuntimeError, OSError) as error:
            self.report({"ERROR"}, f"Fenestra: {error}")
            return {"CANCELLED"}
        for message in imported.warnings:
            self.report({"WARNING"}, f"Fenestra: {message}")
        self.report({"INFO"}, f"Imported {len(imported.objects)} objects from {path.name}")
        return {"FINISHED"}


def sensor_rows(obj):
    """(face, x, y, z, nx, ny, nz, lux) per face of a sensor grid, in world space."""
    from .export.mesh import matrix_array
    from .export.sensors import face_centres_normals
    mesh = obj.data
    attribute = mesh.attributes.get(LUX_ATTRIBUTE)
    if attribute is None:
        return None
    lux = np.empty(len(mesh.polygons), dtype=np.float32)
    attribute.data.foreach_get("value", lux)
    centres, normals = face_centres_normals(mesh, matrix_array(obj.matrix_world))
    return [(i, *centres[i], *normals[i], float(lux[i])) for i in range(len(lux))]


class FENESTRA_OT_export_sensor_csv(bpy.types.Operator, ExportHelper):
    """Write the illuminance of the active sensor grid (face attribute fenestra_lux) as CSV"""
    bl_idname = "fenestra.export_sensor_csv"
    bl_label = "Export Illuminance CSV"
    bl_options = {"REGISTER"}

    filename_ext = ".csv"
    filter_glob: StringProperty(default="*.csv", options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH" and obj.mode == "OBJECT"

    def execute(self, context):
        obj = context.active_object
        rows = sensor_rows(obj)
        if rows is None:
            self.report({"ERROR"}, f"'{obj.name}' has no {LUX_ATTRIBUTE} attribute: render "
                                   f"with it flagged as a sensor grid first")
            return {"CANCELLED"}
        with open(bpy.path.abspath(self.filepath), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["face", "x", "y", "z", "nx", "ny", "nz", "illuminance_lux"])
            w.writerows(rows)
        self.report({"INFO"}, f"Wrote {len(rows)} sensors to {self.filepath}")
        return {"FINISHED"}


classes = (FENESTRA_OT_tag_faces, FENESTRA_OT_select_tagged, FENESTRA_OT_export_scene,
           FENESTRA_OT_import_scene, FENESTRA_OT_export_sensor_csv)


def register() -> None:
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister() -> None:
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)

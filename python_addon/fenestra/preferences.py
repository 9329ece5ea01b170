"""Add-on preferences: the state of the native core, and how to build it when it is missing.
Registered even when `fenestra._core` does not import, so the user sees why there is no
engine instead of a traceback."""
from __future__ import annotations

import pathlib

import bpy

PACKAGE = __package__ or "fenestra"


def status_lines() -> tuple[bool, list[str]]:
    """(core available, lines of text for the preferences)."""
    import fenestra
    package_dir = pathlib.Path(fenestra.__file__).resolve().parent
    if fenestra.core_available():
        return True, [f"Native core loaded: {pathlib.Path(fenestra._core.__file__).name}",
                      f"Package: {package_dir}"]
    root = package_dir.parents[1] if len(package_dir.parents) > 1 else package_dir
    return False, [
        "The native core (fenestra._core) could not be imported, so the Fenestra render "
        "engine is not available.",
        f"Error: {fenestra.core_import_error()}",
        "Build it from the repository root with:  tools/setup.sh",
        "(or tools/build.sh when the Debian packages are installed), then run",
        "tools/install_blender_addon.sh and restart Blender.",
        f"Package: {package_dir}",
        f"Repository (if this is a checkout): {root}",
    ]


class FenestraPreferences(bpy.types.AddonPreferences):
    bl_idname = PACKAGE

    def draw(self, _context):
        ok, lines = status_lines()
        col = self.layout.column()
        for i, line in enumerate(lines):
            col.label(text=line, icon=("CHECKMARK" if ok else "ERROR") if i == 0 else "NONE")


def register() -> None:
    bpy.utils.register_class(FenestraPreferences)


def unregister() -> None:
    bpy.utils.unregister_class(FenestraPreferences)

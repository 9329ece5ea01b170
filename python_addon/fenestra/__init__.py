"""Fenestra: physically based daylight simulation for building interiors.

The library works in any Python that can import the built core (``fenestra._core``); the
Blender add-on lives in the same package and imports ``bpy`` only when Blender registers it.
"""
from __future__ import annotations

bl_info = {
    "name": "Fenestra",
    "author": "Fenestra developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Render Properties > Render Engine > Fenestra",
    "description": "Physically based daylight simulation with portal and adaptive emission",
    "category": "Render",
}

try:
    from . import _core
except ImportError as error:  # the native module is not built, or was built for another Python
    _core = None
    _core_import_error: ImportError | None = error
else:
    _core_import_error = None

if _core is not None:
    from ._core import Camera, Scene, Sensors, Session, Sky, Sun, load_scene
    from .materials import Black, Diffuse, Emitter, Glass

__all__ = ["Scene", "Sky", "Sun", "Camera", "Sensors", "Session", "load_scene",
           "Diffuse", "Black", "Glass", "Emitter"]


# Blender add-on modules, registered in this order (unregistered in reverse). They import bpy,
# so they are imported only when Blender calls register().
_BLENDER_MODULES = ("caches", "properties", "operators", "engine_viewport", "engine", "ui", "overlay")
_registered: list = []


def register() -> None:
    """Called by Blender when the add-on is enabled. Without the native core only the
    preferences are registered; they show the import error and how to build."""
    import importlib

    from . import preferences
    preferences.register()
    _registered.append(preferences)
    if _core is None:
        import sys
        print(f"Fenestra: the native core did not import ({_core_import_error}); the render "
              f"engine is disabled. Build it with tools/setup.sh (see the add-on preferences).",
              file=sys.stderr)
        return
    for name in _BLENDER_MODULES:
        module = importlib.import_module(f"{__name__}.{name}")
        module.register()
        _registered.append(module)


def unregister() -> None:
    while _registered:
        _registered.pop().unregister()


def core_available() -> bool:
    """Whether the native core imported; see `core_import_error` when it did not."""
    return _core is not None


def core_import_error() -> str | None:
    return None if _core_import_error is None else str(_core_import_error)

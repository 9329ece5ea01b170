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


def core_available() -> bool:
    """Whether the native core imported; see `core_import_error` when it did not."""
    return _core is not None


def core_import_error() -> str | None:
    return None if _core_import_error is None else str(_core_import_error)

"""Per-object results that are costly to recompute on every redraw: the tag counts of the
Fenestra panel and the overlays' triangles (in Edit Mode both loop over every face in Python).
They are kept until something may have changed them: a depsgraph update of geometry or a
transform, a file load, an undo or redo step, or a Fenestra operator that writes tags."""
from __future__ import annotations

import bpy

_caches: list[dict] = []


def new_cache() -> dict:
    """A dict that clear_all() and the handlers below empty."""
    cache: dict = {}
    _caches.append(cache)
    return cache


def clear_all() -> None:
    for cache in _caches:
        cache.clear()


@bpy.app.handlers.persistent
def _on_depsgraph_update(_scene, depsgraph) -> None:
    for update in depsgraph.updates:
        if update.is_updated_geometry or update.is_updated_transform:
            clear_all()
            return


@bpy.app.handlers.persistent
def _on_load_or_undo(*_args) -> None:
    clear_all()


def _handlers() -> list:
    h = bpy.app.handlers
    return [(h.depsgraph_update_post, _on_depsgraph_update), (h.load_post, _on_load_or_undo),
            (h.undo_post, _on_load_or_undo), (h.redo_post, _on_load_or_undo)]


def register() -> None:
    for handlers, handler in _handlers():
        if handler not in handlers:
            handlers.append(handler)


def unregister() -> None:
    for handlers, handler in _handlers():
        if handler in handlers:
            handlers.remove(handler)
    clear_all()

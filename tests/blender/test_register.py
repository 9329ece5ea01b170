"""Registering and unregistering the add-on."""
import pytest

pytestmark = pytest.mark.blender


def engines():
    import bpy
    return {cls.bl_idname for cls in bpy.types.RenderEngine.__subclasses__()
            if getattr(cls, "is_registered", False)}


def test_import_without_blender():
    """Plain Debian python3 (no bpy): the library imports and imports no add-on module."""
    import subprocess
    from conftest import ROOT
    code = ("import sys, fenestra; print(fenestra.core_available(), 'bpy' in sys.modules, "
            "sorted(m for m in sys.modules if m.startswith('fenestra.')))")
    run = subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True,
                         env={"PYTHONPATH": str(ROOT / "python_addon"), "PATH": "/usr/bin:/bin"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "True False ['fenestra._core', 'fenestra.materials']"
    import fenestra
    assert callable(fenestra.register) and callable(fenestra.unregister)
    assert fenestra.bl_info["blender"] >= (3, 4, 0)


def test_registered(addon):
    import bpy
    assert "FENESTRA" in engines()
    scene = bpy.context.scene
    scene.render.engine = "FENESTRA"
    assert scene.render.engine == "FENESTRA"
    assert hasattr(scene, "fenestra") and hasattr(bpy.types.Material, "fenestra")
    assert scene.fenestra.emission == "portal+adaptive"  # the least noisy everywhere measured
    assert hasattr(bpy.ops.fenestra, "tag_faces") and hasattr(bpy.ops.fenestra, "export_scene")
    assert "fenestra" in bpy.context.preferences.addons
    assert bpy.context.preferences.addons["fenestra"].preferences is not None
    menu = bpy.types.VIEW3D_MT_edit_mesh_faces
    from fenestra import ui
    assert ui._menu_entry in menu._dyn_ui_initialize()


def test_unregister_register_cycle(addon):
    import bpy
    import numpy as np
    import fenestra
    from fenestra import engine
    engine._ready.put({"sensors": np.ones(3)})  # a result the timer has not written yet
    fenestra.unregister()
    try:
        assert "FENESTRA" not in engines()
        assert not bpy.app.timers.is_registered(engine._lux_timer)
        assert engine._on_render_end not in bpy.app.handlers.render_complete
        assert engine._on_render_end not in bpy.app.handlers.render_cancel
        assert engine._ready.empty()
        assert not hasattr(bpy.types.Scene, "fenestra")
        assert not hasattr(bpy.types, "FENESTRA_OT_tag_faces")
        assert not hasattr(bpy.types, "VIEW3D_PT_fenestra_tags")
    finally:
        fenestra.register()
    assert "FENESTRA" in engines()
    assert hasattr(bpy.types.Scene, "fenestra")
    assert hasattr(bpy.types, "FENESTRA_OT_tag_faces")
    assert bpy.app.timers.is_registered(engine._lux_timer)

"""Writes inner_room.blend: the inner room of inner_room.fenestra.json (make_inner_room.py) as a
Blender file for the Fenestra add-on. The same geometry (one object per mesh of the scene file,
in its order), materials (Principled BSDF; the glass's transmissivity on its Fenestra panel),
portal tags (the INT face attribute fenestra_portal: the south pane 1, the north doorway's reveal
3), camera (160 x 120, 65 deg horizontal), CIE sky type 12 with 15 klux and the sun at 32 deg,
azimuth 225 deg, 70 klux (World > Fenestra, manual sun position) and the eight sensors (the
sensor-grid object `sensors`, one 10 cm square per sensor). scene["fenestra_region"] keeps the
measurement region of the scene file.

Usage (from the repository root):
    blender -b --factory-startup --python scenes/inner_room/make_inner_room_blend.py [-- OUT.blend]
then render it headless:
    blender -b --addons fenestra scenes/inner_room/inner_room.blend -E FENESTRA -f 1
(`--addons fenestra` when the add-on is not enabled in the preferences; tools/install_blender_addon.sh
enables it).
"""
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from _blend import write_scene_blend  # noqa: E402

write_scene_blend(HERE / "inner_room.fenestra.json", HERE / "inner_room.blend",
                  emission="portal+adaptive", time_limit=20.0, pass_limit=0)

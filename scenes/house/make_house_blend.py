"""Writes house.blend: the two-storey house of house_tagged.fenestra.json (make_house.py) as a
Blender file for the Fenestra add-on. The same geometry (one object per mesh of the scene file,
in its order: walls, slabs, roof, the 20 window panes `window_<facade>_<storey>_<i>`, ...),
materials (Principled BSDF; the panes' transmissivity on their Fenestra panel), portal tags
(every pane tagged 1, window, in the INT face attribute fenestra_portal; clear them in Edit Mode
for the untagged house.fenestra.json), camera (160 x 120, 75 deg horizontal, in the upper SW
bedroom), CIE sky type 12 with 15 klux and the sun at 35 deg, azimuth 235 deg, 70 klux (World >
Fenestra, manual sun position) and the 16 sensors (the sensor-grid object `sensors`).
scene["fenestra_region"] keeps the measurement region of the scene file.

Usage (from the repository root):
    blender -b --factory-startup --python scenes/house/make_house_blend.py [-- OUT.blend]
    blender -b --addons fenestra scenes/house/house.blend -E FENESTRA -f 1
"""
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from _blend import write_scene_blend  # noqa: E402

write_scene_blend(HERE / "house_tagged.fenestra.json", HERE / "house.blend",
                  emission="portal+adaptive", time_limit=30.0, pass_limit=0)

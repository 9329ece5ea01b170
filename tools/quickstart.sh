#!/usr/bin/env bash
# README command 1: set up, build, install the Blender add-on, render the inner room headlessly
# through Blender (scenes/inner_room/inner_room.blend, engine FENESTRA) into out/inner_room.exr
# (multilayer: Combined, Luminance in absolute cd/m², Noise) and out/inner_room.png, then the
# default scene with the command line into out/. FENESTRA_SECONDS (default 20) is each render's
# time budget.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/install_blender_addon.sh
seconds="${FENESTRA_SECONDS:-20}"
mkdir -p out
FENESTRA_SECONDS="$seconds" blender -b --addons fenestra scenes/inner_room/inner_room.blend \
  --python-exit-code 1 --python-expr '
import os, bpy
scene = bpy.context.scene
scene.fenestra.time_limit = float(os.environ["FENESTRA_SECONDS"])
scene.fenestra.pass_limit = 0
out = os.path.abspath("out")
scene.render.filepath = os.path.join(out, "inner_room.exr")
bpy.ops.render.render(write_still=True)
settings = scene.render.image_settings
settings.file_format = "PNG"
settings.color_depth = "8"
bpy.data.images["Render Result"].save_render(os.path.join(out, "inner_room.png"), scene=scene)
print("Fenestra: wrote out/inner_room.exr and out/inner_room.png")
'
/usr/bin/python3 scenes/daylit_room/make_daylit_room.py
PYTHONPATH=python_addon /usr/bin/python3 -m fenestra render \
  scenes/daylit_room/daylit_room.fenestra.json --seconds "$seconds" --out out

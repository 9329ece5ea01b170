#!/usr/bin/env bash
# README command 1: set up, build, install the Blender add-on, and render the default scene
# into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/install_blender_addon.sh
/usr/bin/python3 scenes/daylit_room/make_daylit_room.py
PYTHONPATH=python_addon /usr/bin/python3 -m fenestra render \
  scenes/daylit_room/daylit_room.fenestra.json --seconds "${FENESTRA_SECONDS:-20}" --out out

#!/usr/bin/env bash
# README command 2: build if needed, then the C++ tests (ctest), the Python tests (pytest),
# and the Blender add-on's tests (pytest inside Blender's own Python, headless).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d build ] || tools/setup.sh
tools/build.sh
(cd build && ctest --output-on-failure -j2)
PYTHONPATH=python_addon /usr/bin/python3 -m pytest -q tests/python
tests/blender/run_all.sh -q

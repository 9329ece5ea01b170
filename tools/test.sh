#!/usr/bin/env bash
# README command 2: build if needed, then the C++ tests (ctest), the Python tests (pytest),
# and the Blender add-on's tests (pytest inside Blender's own Python, headless).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d build ] || tools/setup.sh
tools/build.sh
(cd build && ctest --output-on-failure -j2)
# Two test files at a time (pytest-xdist): each session keeps all cores, and one file's
# single-threaded work (scene set-up, density rebuilds, checks) overlaps the other's passes.
# Results do not change: they depend on the seed and the thread count only. The slowest
# tests are listed at the end, to keep CI's time in view.
PYTHONPATH=python_addon /usr/bin/python3 -m pytest -q -n 2 --dist loadfile --durations=12 \
    tests/python
tests/blender/run_all.sh -q

#!/usr/bin/env bash
# README command 2: build if needed, then the C++ tests (ctest) and the Python tests (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d build ] || tools/setup.sh
tools/build.sh
(cd build && ctest --output-on-failure -j2)
PYTHONPATH=python_addon /usr/bin/python3 -m pytest -q tests/python

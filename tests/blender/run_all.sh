#!/usr/bin/env bash
# The headless Blender test suite (pytest inside Blender's Python); exits with pytest's code.
#   tests/blender/run_all.sh [pytest args]     e.g. -q, -k export, -x
set -uo pipefail
cd "$(dirname "$0")/../.."
if ! command -v blender >/dev/null; then
  echo "run_all.sh: blender is not installed (tools/install_blender_addon.sh installs it)" >&2
  exit 2
fi
blender -b --factory-startup --python-exit-code 3 --python tests/blender/run_tests.py -- "$@"

#!/usr/bin/env bash
# The GUI test alone: Rendered viewport in Blender's real window under Xvfb (software OpenGL).
# Screenshots and logs go to tests/artifacts/gui/. (run_all.sh runs it too, when xvfb-run exists.)
set -uo pipefail
cd "$(dirname "$0")/../.."
if ! command -v xvfb-run >/dev/null; then
  echo "run_gui.sh: xvfb-run is not installed (apt-get install xvfb)" >&2
  exit 2
fi
exec tests/blender/run_all.sh gui/test_viewport_gui.py "$@"

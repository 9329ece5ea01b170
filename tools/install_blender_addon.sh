#!/usr/bin/env bash
# Installs the Fenestra add-on for the current user's Blender, without opening the preferences:
#   1. installs Blender from Debian when it is missing;
#   2. builds the native module when it is missing (tools/build.sh);
#   3. links python_addon/fenestra (with the built _core .so) into Blender's user add-on
#      directory (--copy copies instead, for a checkout that will move);
#   4. enables the add-on and saves the user preferences.
# Idempotent: running it again refreshes the link/copy and leaves the add-on enabled.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
mode=link
[ "${1:-}" = "--copy" ] && mode=copy

if ! command -v blender >/dev/null; then
  echo "installing Blender from Debian"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq blender
fi

if ! ls python_addon/fenestra/_core*.so >/dev/null 2>&1; then
  echo "the native module is not built; building"
  [ -d build ] || tools/setup.sh
  tools/build.sh
fi

# Ask Blender where its user add-ons live (honours BLENDER_USER_SCRIPTS).
addons="$(blender -b --factory-startup --python-expr \
  'import bpy; print("ADDONS=" + bpy.utils.user_resource("SCRIPTS", path="addons", create=True))' \
  2>/dev/null | sed -n 's/^ADDONS=//p')"
if [ -z "$addons" ]; then
  echo "could not ask Blender for its user add-on directory" >&2
  exit 1
fi
mkdir -p "$addons"
target="$addons/fenestra"
if [ -L "$target" ] || [ -e "$target" ]; then
  rm -rf "$target"
fi
if [ "$mode" = copy ]; then
  cp -r "$root/python_addon/fenestra" "$target"
  find "$target" -name __pycache__ -prune -exec rm -rf {} +
else
  ln -s "$root/python_addon/fenestra" "$target"
fi
echo "add-on: $target -> $root/python_addon/fenestra ($mode)"

# Enable and save the preferences (user preferences, so no --factory-startup here).
out="$(blender -b --python-expr '
import sys, bpy, addon_utils
bpy.ops.preferences.addon_enable(module="fenestra")
bpy.ops.wm.save_userpref()
import fenestra
loaded, enabled = addon_utils.check("fenestra")
print("FENESTRA enabled=%s core=%s" % (enabled, fenestra.core_available()))
if not fenestra.core_available():
    print("FENESTRA error=%s" % fenestra.core_import_error())
' 2>&1)" || { echo "$out" >&2; exit 1; }
status="$(echo "$out" | grep '^FENESTRA' || true)"
echo "$status"
echo "$status" | grep -q "enabled=True core=True" || {
  echo "the add-on is installed but not fully working; see the messages above" >&2
  exit 1
}
echo "done: Render Properties > Render Engine > Fenestra (or blender -b file.blend -E FENESTRA -f 1)"

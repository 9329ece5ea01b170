#!/usr/bin/env bash
# Installs the Debian packages Fenestra needs (when missing) and builds it in Release.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libembree-dev libopenimageio-dev libtbb-dev
          pybind11-dev nlohmann-json3-dev libgtest-dev python3-dev python3-numpy
          python3-pytest python3-pytest-xdist python3-matplotlib fonts-dejavu-core libqhull-dev
          blender xvfb)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi

tools/build.sh

#!/usr/bin/env bash
# Installs everything RigTransfer needs on Debian 12 (run as root). Safe to run again.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev
  libvtk9-dev libeigen3-dev libcgal-dev libassimp-dev libceres-dev nlohmann-json3-dev
  xvfb xauth libgl1-mesa-dri assimp-testmodels minetest-data
  clang clang-14 libclang-rt-14-dev desktop-file-utils dpkg-dev file python3 gzip
  blender python3-numpy   # the peer that round-trip tests and the speed benchmark compare with (headless)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The Khronos glTF Validator (npm), run by ctest's test_export_roundtrip: into the repo-local, gitignored
# .cache/node (the test's RT_NODE_MODULES). Node.js from Debian when no node/npm is on PATH.
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -f "$repo/.cache/node/node_modules/gltf-validator/package.json" ]; then
  npm install --silent --no-audit --no-fund --prefix "$repo/.cache/node" gltf-validator@2.0.0-dev.3.10 ||
    echo "setup: WARNING: npm could not install gltf-validator (ctest's test_export_roundtrip will fail)"
fi
echo "setup: all packages present"

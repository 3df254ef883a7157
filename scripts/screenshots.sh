#!/usr/bin/env bash
# Screenshots for docs/user-guide.md and README.md, taken from the real app under Xvfb:
#   bash scripts/screenshots.sh [BUILD_DIR]
# Runs `rigtransfer --screenshot-tour docs/images SOURCE TARGET MARKERS` (a hidden option that drives the window
# through a whole transfer on the bundled samples and grabs it after each step).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
out="$here/docs/images"
mkdir -p "$out"
cmake --build "$build" --target rigtransfer
# A private settings folder, so the user's saved window layout does not change the pictures.
export XDG_CONFIG_HOME="$(mktemp -d)"
export XDG_DATA_HOME="$XDG_CONFIG_HOME"
xvfb-run -a -s "-screen 0 1920x1080x24" "$build/rigtransfer" --screenshot-tour "$out" \
  "$here/resources/samples/m_naked.gltf" "$here/resources/samples/f_dress.obj" \
  "$here/tests/data/markers/m_naked_to_f_dress.json"
rm -rf "$XDG_CONFIG_HOME"
ls -l "$out"

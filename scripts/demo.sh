#!/usr/bin/env bash
# The main job on the bundled samples: transfer m_naked's skeleton, skin and clips onto the static
# f_dress.obj and m_robe.obj (committed marker files), write .glb files, and print the quality table
# against the artists' rigs, next to the closest-point baseline.
# Usage: demo.sh CLI SAMPLES_DIR OUT_DIR
set -euo pipefail
cli="$1"; samples="$2"; out="$3"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
markers="$root/tests/data/markers"
mkdir -p "$out"
"$cli" inspect "$samples/m_naked.gltf"
echo
"$cli" transfer --source "$samples/m_naked.gltf" \
  --target "$samples/f_dress.obj" --markers "$markers/m_naked_to_f_dress.json" -o "$out/f_dress_rigged.glb" \
  --target "$samples/m_robe.obj"  --markers "$markers/m_naked_to_m_robe.json"  -o "$out/m_robe_rigged.glb"
echo
"$cli" transfer --quiet --baseline --source "$samples/m_naked.gltf" \
  --target "$samples/f_dress.obj" --markers "$markers/m_naked_to_f_dress.json" -o "$out/f_dress_baseline.glb" \
  --target "$samples/m_robe.obj"  --markers "$markers/m_naked_to_m_robe.json"  -o "$out/m_robe_baseline.glb" 2>/dev/null
echo
for n in f_dress m_robe; do
  "$cli" evaluate --result "$out/${n}_rigged.glb" --baseline "$out/${n}_baseline.glb" --reference "$samples/$n.gltf"
  echo
done
"$cli" inspect "$out/f_dress_rigged.glb"
echo "demo: outputs in $out"

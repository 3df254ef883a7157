#!/usr/bin/env bash
# The main job on the bundled samples. Usage: demo.sh CLI SAMPLES_DIR OUT_DIR
set -euo pipefail
cli="$1"; samples="$2"; out="$3"
for f in m_naked.gltf f_dress.obj m_robe.obj horse_celtic.gltf; do
  "$cli" inspect "$samples/$f"
  echo
done
"$cli" convert "$samples/m_naked.gltf" "$out/m_naked.glb"
echo "demo: outputs in $out"

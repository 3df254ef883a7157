#!/usr/bin/env bash
# The quality table of docs/quality.md: every pair, our method next to the closest-point baseline.
# Usage: scripts/quality.sh BUILD_DIR OUT_DIR
# RT_TRANSFER_OPTS: extra options for the method's transfer (not the baseline's), e.g. "--skin-stiffness 5e-4".
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-quality}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$build/rigtransfer-cli"; samples="$root/resources/samples"; markers="$root/tests/data/markers"
mkdir -p "$out/targets"
"$build/rigtransfer-make-targets" "$samples" "$markers" "$out/targets" >/dev/null
run() {  # name target reference markerfile
  "$cli" transfer --quiet --source "$samples/m_naked.gltf" --target "$2" --markers "$4" -o "$out/$1.glb" ${RT_TRANSFER_OPTS:-} >/dev/null 2>&1
  "$cli" transfer --quiet --baseline --source "$samples/m_naked.gltf" --target "$2" --markers "$4" -o "$out/$1_baseline.glb" >/dev/null 2>&1
  "$cli" evaluate --result "$out/$1.glb" --baseline "$out/$1_baseline.glb" --reference "$3" | tail -n 2
}
for n in f_dress m_robe; do
  run "$n" "$samples/$n.obj" "$samples/$n.gltf" "$markers/m_naked_to_$n.json"
done
for n in m_naked f_dress m_robe; do
  for kind in reposed proportions; do
    t="${n}_$kind"
    run "$t" "$out/targets/$t.obj" "$out/targets/$t.gltf" "$out/targets/m_naked_to_$t.json"
  done
done

#!/usr/bin/env bash
# The pose fit's evidence for the probed bone lengths as a set (ArticulatedPrefitParams::lengthSetEvidence;
# lengths are kept only at >= 2), per case of issue 12's test set outside invariance and naming: the numbers
# behind that constant in docs/quality.md. Usage: scripts/length_evidence.sh BUILD_DIR OUT_DIR
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-length-evidence}"
root="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out/targets"
"$build/rigtransfer-make-targets" --set "$root/resources/samples" "$root/tests/data/markers" "$out/targets" >"$out/make_targets.log"
echo "| case | group | set evidence |"
echo "| --- | --- | ---: |"
tail -n +2 "$out/targets/cases.tsv" | while IFS=$'\t' read -r name group src tgt ref mk how same; do
  case $group in naming|invariance) continue ;; esac
  e=$("$build/rigtransfer-cli" transfer --source "$src" --target "$tgt" --markers "$mk" -o "$out/result.glb" 2>/dev/null |
      sed -n 's/.*evidence of the set \([0-9.]*\).*/\1/p')
  echo "| $name | $group | ${e:-none probed} |"
done

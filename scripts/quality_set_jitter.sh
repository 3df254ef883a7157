#!/usr/bin/env bash
# Issue 12's test set with imprecise markers: every case's target markers moved 1 % of the target's marker
# spread diagonal in a random direction (seeded by the case name, so the same every run), then snapped to the
# nearest vertex by the loader (position-only pairs), as a hand-placed marker might be. Runs the method only
# and prints a table (mean / max deformation, joint mean, in % of the diagonal) and the sums, so a change can
# be measured on exact markers (scripts/quality_set.sh) and on imprecise ones.
# Usage: scripts/quality_set_jitter.sh BUILD_DIR OUT_DIR
# RT_TRANSFER_OPTS: extra options for the transfer. RT_JITTER: the offset as a fraction (default 0.01).
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-quality-jitter}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$build/rigtransfer-cli"
mkdir -p "$out/targets" "$out/results" "$out/markers"
"$build/rigtransfer-make-targets" --set "$root/resources/samples" "$root/tests/data/markers" "$out/targets" >"$out/make_targets.log"
tail -n +2 "$out/targets/cases.tsv" | while IFS=$'\t' read -r name group src tgt ref mk how same; do
  case $group in naming|invariance) continue ;; esac
  jm="$out/markers/$name.json"
  python3 - "$mk" "$jm" "$name" "${RT_JITTER:-0.01}" <<'PY'
import json, math, random, sys, zlib
m = json.load(open(sys.argv[1]))
rng = random.Random(zlib.crc32(sys.argv[3].encode()))
ps = [p["targetPosition"] for p in m["pairs"]]
diag = math.dist([min(p[i] for p in ps) for i in range(3)], [max(p[i] for p in ps) for i in range(3)])
for p in m["pairs"]:
    d = [rng.gauss(0, 1) for _ in range(3)]
    n = math.sqrt(sum(x * x for x in d))
    p["targetPosition"] = [p["targetPosition"][i] + float(sys.argv[4]) * diag * d[i] / n for i in range(3)]
    p["target"] = -1
json.dump(m, open(sys.argv[2], "w"))
PY
  r="$out/results/$name"
  rm -f "$r.glb"
  # shellcheck disable=SC2086  # RT_TRANSFER_OPTS is a list of options
  "$cli" transfer --quiet --source "$src" --target "$tgt" --markers "$jm" -o "$r.glb" ${RT_TRANSFER_OPTS:-} >"$r.log" 2>&1 || true
  if [ -f "$r.glb" ] && "$cli" evaluate --json --result "$r.glb" --reference "$ref" >"$r.json" 2>/dev/null; then
    python3 -c "import json,sys; d=json.load(open('$r.json'))[0]; print('| $name | $group | %.3f | %.3f | %.3f |' % (d['deformMeanPct'], d['deformMaxPct'], d['jointMeanPct']))"
  else
    echo "| $name | $group | failed | | |"
  fi
done > "$out/table.md"
echo "| case | group | deform mean % | deform max % | joint mean % |"
echo "| --- | --- | ---: | ---: | ---: |"
cat "$out/table.md"
awk -F'|' '$4 ~ /[0-9]/ {s += $4; m += $5; n++} END {printf "\n%d cases; sum of means %.2f, sum of maxima %.1f\n", n, s, m}' "$out/table.md"

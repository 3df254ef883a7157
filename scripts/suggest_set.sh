#!/usr/bin/env bash
# Issue 18's measurement: every case of issue 12's test set (`rigtransfer-make-targets --set`, cases.tsv),
# plus cases turned about the vertical by further angles (`rigtransfer-turn-case`, the set's own way of
# turning), transferred once with the case's committed/generated marker file and once with no --markers
# (`transfer` then uses `suggest-markers`' pairs), both scored against the reference by
# `rigtransfer-cli evaluate --json`. Prints a markdown table: per case the deformation mean and max of both,
# their differences and whether the suggested transfer is within issue 18's bounds (mean within 0.1 %, max
# within 1 % of the diagonal of the committed markers' transfer), then the count and the wall time.
# Usage: scripts/suggest_set.sh BUILD_DIR OUT_DIR
# RT_SET_FILTER: only the cases whose name matches this extended regular expression (default: all).
# RT_TURNS: the extra angles (default "30 90 180 270"), applied to RT_TURN_CASES (default below).
# RT_MIRROR_TURNS: the angles of the cases mirrored in depth (default "0 90"), of RT_MIRROR_CASES (default:
# RT_TURN_CASES).
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-suggest-set}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$build/rigtransfer-cli"; samples="$root/resources/samples"; markers="$root/tests/data/markers"
mkdir -p "$out/targets" "$out/results" "$out/turned"
start=$(date +%s)
"$build/rigtransfer-make-targets" --set "$samples" "$markers" "$out/targets" >"$out/make_targets.log"
cases="$out/cases.tsv"
cp "$out/targets/cases.tsv" "$cases"
turn_cases="${RT_TURN_CASES:-m_naked_self f_dress m_robe m_naked_reposed horse_tessalian horse_celtic_front_fwd30 m_naked_combo_b}"
for base in $turn_cases; do
  line=$(awk -F'\t' -v n="$base" '$1 == n' "$out/targets/cases.tsv")
  [ -n "$line" ] || continue
  IFS=$'\t' read -r name group src tgt ref mk how same <<<"$line"
  for deg in ${RT_TURNS:-30 90 180 270}; do
    p="$out/turned/${name}_yaw$deg"
    "$build/rigtransfer-turn-case" "$src" "$ref" "$mk" "$deg" "$p" >"$p.log" 2>&1 || continue
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t\n' "${name}_yaw$deg" turned "$src" "$p.obj" "$p.gltf" "$p.json" \
      "$how, turned $deg deg about Y" >>"$cases"
  done
done

# Mirrored in depth (`rigtransfer-turn-case --mirror-depth`): the target is the reference's static copy with
# z → −z (then turned by the angle), scored against the reference turned by 180° more, the rig a symmetric
# body so mirrored has; its markers are the turned ones snapped onto the mirrored target.
mirror_cases="${RT_MIRROR_CASES:-$turn_cases}"
for base in $mirror_cases; do
  line=$(awk -F'\t' -v n="$base" '$1 == n' "$out/targets/cases.tsv")
  [ -n "$line" ] || continue
  IFS=$'\t' read -r name group src tgt ref mk how same <<<"$line"
  for deg in ${RT_MIRROR_TURNS:-0 90}; do
    p="$out/turned/${name}_mirror$deg"
    "$build/rigtransfer-turn-case" --mirror-depth "$src" "$ref" "$mk" "$deg" "$p" >"$p.log" 2>&1 || continue
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t\n' "${name}_mirror$deg" mirrored "$src" "$p.obj" "$p.gltf" "$p.json" \
      "$how, mirrored in depth, turned $deg deg about Y" >>"$cases"
  done
done

. "$root/scripts/set_common.sh"  # score(), table()
tail -n +2 "$cases" | while IFS=$'\t' read -r name group src tgt ref mk how same; do
  if [ -n "${RT_SET_FILTER:-}" ] && ! [[ "$name" =~ $RT_SET_FILTER ]]; then continue; fi
  r="$out/results/$name"
  rm -f "$r.glb" "$r.suggested.glb"
  "$cli" transfer --quiet --source "$src" --target "$tgt" --markers "$mk" -o "$r.glb" ${RT_TRANSFER_OPTS:-} >"$r.log" 2>&1 || true
  "$cli" transfer --quiet --source "$src" --target "$tgt" -o "$r.suggested.glb" ${RT_TRANSFER_OPTS:-} >"$r.suggested.log" 2>&1 || true
  score "$r.glb" "$ref" "$r.json"
  score "$r.suggested.glb" "$ref" "$r.suggested.json"
done

table <<'PY'
import os, re
from set_results import arguments, load
cases, results, seconds, flt = arguments()
def pairs(log):
    try:
        m = re.search(r"using (\d+) suggested marker pairs \([^,]*, ([0-9.]+) s\)", open(log).read())
        return (m.group(1), m.group(2)) if m else ("-", "-")
    except OSError:
        return ("-", "-")
print("| case | group | committed mean % | committed max % | suggested mean % | suggested max % | Δ mean | Δ max | pairs | suggest s | bounds |")
print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
n = ok = 0
sums = [0.0, 0.0, 0.0, 0.0]
for line in open(cases).read().splitlines()[1:]:
    name, group = line.split("\t")[:2]
    if flt and not re.search(flt, name): continue
    c, s = load(f"{results}/{name}.json"), load(f"{results}/{name}.suggested.json")
    k, t = pairs(f"{results}/{name}.suggested.log")
    n += 1
    if c is None or s is None:
        print(f"| {name} | {group} | {'failed' if c is None else '%.3f' % c['deformMeanPct']} | | {'failed' if s is None else '%.3f' % s['deformMeanPct']} | | | | {k} | {t} | {'suggested failed' if s is None else 'committed failed'} |")
        continue
    dm, dx = s["deformMeanPct"] - c["deformMeanPct"], s["deformMaxPct"] - c["deformMaxPct"]
    miss = [x for x, bad in (("mean", dm > 0.1), ("max", dx > 1.0)) if bad]
    ok += not miss
    sums = [a + round(b, 3) for a, b in zip(sums, (c["deformMeanPct"], c["deformMaxPct"], s["deformMeanPct"], s["deformMaxPct"]))]
    note = ""
    if group == "mirrored":  # the body's own asymmetry: the mirrored target against the turned reference
        m = re.search(r"vertices differ by up to ([0-9.]+)%", open(f"{results}/{name}.json.log").read() if os.path.exists(f"{results}/{name}.json.log") else "")
        note = f" (joints {c['jointMeanPct']:.2f} / {s['jointMeanPct']:.2f} %, vertex mismatch {float(m.group(1)):.2f} %)" if m else f" (joints {c['jointMeanPct']:.2f} / {s['jointMeanPct']:.2f} %)"
    print(f"| {name} | {group} | {c['deformMeanPct']:.3f} | {c['deformMaxPct']:.3f} | {s['deformMeanPct']:.3f} | {s['deformMaxPct']:.3f} | {dm:+.3f} | {dx:+.3f} | {k} | {t} | {'ok' if not miss else 'misses ' + ', '.join(miss)}{note} |")
print(f"\n{ok} of {n} cases within issue 18's bounds (suggested within +0.1 % mean, +1 % max of the committed markers' transfer); {seconds} s")
print(f"sums over the cases both transfers scored: committed markers mean {sums[0]:.3f} max {sums[1]:.2f}; suggested mean {sums[2]:.3f} max {sums[3]:.2f}")
PY

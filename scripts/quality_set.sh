#!/usr/bin/env bash
# Issue 12's whole test set in one table: every case (tools/test_set.cpp, written by
# `rigtransfer-make-targets --set`) transferred by the method, the closest-point baseline (`--baseline`) and
# the nearest-copy baseline (`--baseline nearest`), each scored against the case's reference by
# `rigtransfer-cli evaluate --json`. Prints a markdown table, a row per case, whose last column says whether
# the case meets the issue's bounds (or which it misses), then the count and the wall time. A naming case (the
# source and the reference renamed) must score exactly as its unrenamed case (cases.tsv's same_as): its
# bounds column says "differs from NAME" when any of the three scores is off by more than 1e-9.
# Usage: scripts/quality_set.sh BUILD_DIR OUT_DIR
# RT_TRANSFER_OPTS: extra options for the method's transfer (not the baselines'), e.g. "--skin-stiffness 5e-4".
# RT_SET_FILTER: only the cases whose name matches this extended regular expression (default: all).
# The last lines: the count, the method's sums of means and maxima outside naming/invariance (the figures the
# sweeps in docs/quality.md compare), and the naming check.
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-quality-set}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$build/rigtransfer-cli"; samples="$root/resources/samples"; markers="$root/tests/data/markers"
mkdir -p "$out/targets" "$out/results"
start=$(date +%s)
"$build/rigtransfer-make-targets" --set "$samples" "$markers" "$out/targets" >"$out/make_targets.log"
cases="$out/targets/cases.tsv"

# One transfer; a failure leaves no result file and the message in RESULT.log (the table says "failed").
transfer() {  # output log source target markers [options...]
  local o="$1" log="$2" s="$3" t="$4" m="$5"; shift 5
  rm -f "$o"
  "$cli" transfer --quiet --source "$s" --target "$t" --markers "$m" -o "$o" "$@" >"$log" 2>&1 || true
}
. "$root/scripts/set_common.sh"  # score(), table()

tail -n +2 "$cases" | while IFS=$'\t' read -r name group src tgt ref mk how same; do
  if [ -n "${RT_SET_FILTER:-}" ] && ! [[ "$name" =~ $RT_SET_FILTER ]]; then continue; fi
  r="$out/results/$name"
  # shellcheck disable=SC2086  # RT_TRANSFER_OPTS is a list of options
  transfer "$r.glb" "$r.log" "$src" "$tgt" "$mk" ${RT_TRANSFER_OPTS:-}
  transfer "$r.closest.glb" "$r.closest.log" "$src" "$tgt" "$mk" --baseline
  transfer "$r.nearest.glb" "$r.nearest.log" "$src" "$tgt" "$mk" --baseline nearest
  score "$r.glb" "$ref" "$r.json"
  score "$r.closest.glb" "$ref" "$r.closest.json"
  score "$r.nearest.glb" "$ref" "$r.nearest.json"
done

table <<'EOF'
import os, re
from set_results import arguments, load
cases, results, seconds, flt = arguments()
# Issue 12, "Done when": every case mean <= 0.5 %, max <= 5 %, joint mean <= 0.5 %, weight L1 <= 0.15, and the
# method beats both baselines in mean and max; the invariance cases also joints <= 1e-4 of the diagonal
# (0.01 %), weight L1 <= 0.01, deformation max <= 0.05 % (the 0.1 deg frame bound is not measured by evaluate).
# "Beats": strictly lower, or both within 1e-3 % (equal to the float precision of the written files).
def beats(m, b):
    return m < b or (m <= 1e-3 and b <= 1e-3)
def misses(group, m, c, n):
    if m is None: return ["method failed"]
    out = []
    if m["deformMeanPct"] > 0.5: out.append("mean")
    if m["deformMaxPct"] > 5.0: out.append("max")
    if m["jointMeanPct"] > 0.5: out.append("joint")
    if m["weightL1"] > 0.15: out.append("L1")
    if group == "invariance":
        if m["jointMaxPct"] > 0.01: out.append("inv-joint")
        if m["weightL1"] > 0.01: out.append("inv-L1")
        if m["deformMaxPct"] > 0.05: out.append("inv-max")
    for tag, b in (("closest", c), ("nearest", n)):
        if b is None: continue
        if not beats(m["deformMeanPct"], b["deformMeanPct"]): out.append("mean>=" + tag)
        if not beats(m["deformMaxPct"], b["deformMaxPct"]): out.append("max>=" + tag)
    return out
# Naming cases: the method and both baselines score exactly as the unrenamed case (evaluate's JSON numbers).
def differs(a, b):
    if a is None or b is None: return a is not b
    return any(abs(a[k] - b[k]) > 1e-9 for k in a if isinstance(a[k], (int, float)) and k in b)
f = lambda e, k, d=3: "failed" if e is None else ("%.*f" % (d, e[k]))
print("| case | group | deform mean % | deform max % | joint mean % | weight L1 | closest mean % | closest max % | nearest mean % | nearest max % | bounds |")
print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
rows = met = same = renamed = 0
groups = {}
sums = [0.0, 0.0, 0]  # the method's means and maxima over the cases outside naming/invariance
with open(cases) as tsv:
    next(tsv)
    for line in tsv:
        cols = line.rstrip("\n").split("\t")
        name, group, of = cols[0], cols[1], cols[7] if len(cols) > 7 else ""
        if flt and not re.search(flt, name): continue
        m, c, n = (load(os.path.join(results, name + s + ".json")) for s in ("", ".closest", ".nearest"))
        miss = misses(group, m, c, n)
        if of and not (flt and not re.search(flt, of)):
            renamed += 1
            if any(differs(x, load(os.path.join(results, of + s + ".json"))) for x, s in ((m, ""), (c, ".closest"), (n, ".nearest"))):
                miss.append("differs from " + of)
            else:
                same += 1
        rows += 1; met += not miss
        if m is not None and group not in ("naming", "invariance"):
            sums[0] += round(m["deformMeanPct"], 3); sums[1] += round(m["deformMaxPct"], 3); sums[2] += 1
        g = groups.setdefault(group, [0, 0]); g[0] += 1; g[1] += not miss
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (name, group, f(m, "deformMeanPct"), f(m, "deformMaxPct"),
              f(m, "jointMeanPct"), f(m, "weightL1"), f(c, "deformMeanPct"), f(c, "deformMaxPct"), f(n, "deformMeanPct"),
              f(n, "deformMaxPct"), "ok" if not miss else "misses: " + ", ".join(miss)))
print()
print("%d of %d cases meet every bound (%s); %d s" % (met, rows, ", ".join("%s %d/%d" % (k, v[1], v[0]) for k, v in groups.items()), seconds))
print("method, the %d cases outside naming/invariance: sum of the means %.3f, sum of the maxima %.2f" % (sums[2], sums[0], sums[1]))
if renamed:
    print("naming: %d of %d renamed cases score as their unrenamed case (method and both baselines, within 1e-9)" % (same, renamed))
EOF

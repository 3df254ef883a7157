# Shared by the set scripts (quality_set.sh, suggest_set.sh): sourced after `root`, `cli` and `out` are set.
# score RESULT REFERENCE JSON: `evaluate --json` of a result against its reference; a failure (or no result)
# leaves no JSON file and the message in JSON.log.
score() {
  rm -f "$3"
  if [ -f "$1" ]; then "$cli" evaluate --json --result "$1" --reference "$2" >"$3" 2>>"$3.log" || rm -f "$3"; fi
}
# table < SCRIPT: the set's table, a Python script read from standard input, with scripts/set_results.py importable
# and the arguments set_results.arguments() reads: $cases, $out/results, the seconds since $start, RT_SET_FILTER.
table() {
  PYTHONPATH="$root/scripts${PYTHONPATH:+:$PYTHONPATH}" \
    python3 - "$cases" "$out/results" "$(( $(date +%s) - start ))" "${RT_SET_FILTER:-}"
}

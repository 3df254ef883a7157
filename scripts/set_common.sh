# Shared by the set scripts (quality_set.sh, suggest_set.sh): sourced after `cli` is set.
# score RESULT REFERENCE JSON: `evaluate --json` of a result against its reference; a failure (or no result)
# leaves no JSON file and the message in JSON.log.
score() {
  rm -f "$3"
  if [ -f "$1" ]; then "$cli" evaluate --json --result "$1" --reference "$2" >"$3" 2>>"$3.log" || rm -f "$3"; fi
}

#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang and runs each for a fixed number of inputs over its corpus
# (fuzz/corpus/<name>), with a fixed seed: a CI run does the same amount of work as a local one, however
# fast the machine (a time limit would explore further on a faster machine and fail there first). New
# inputs go to a
# scratch folder; crashes fail the run and are saved in build-fuzz/artifacts for adding to tests/data as
# regression files. Usage: fuzz.sh [RUNS] (default 150000, about a minute per harness here).
# For open-ended exploration run a harness by hand with -max_total_time instead.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
runs="${1:-150000}"
CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > build-fuzz.configure.log
cmake --build build-fuzz -j "$(nproc)"
mkdir -p build-fuzz/artifacts
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1"
failed=0; passed=0
for harness in build-fuzz/fuzz_*; do
  case "$harness" in *.log) continue ;; esac
  [ -f "$harness" ] && [ -x "$harness" ] || continue
  name="$(basename "$harness")"; corpus="fuzz/corpus/${name#fuzz_}"
  corpus="${corpus%_file}s"
  [ -d "$corpus" ] || corpus="fuzz/corpus/${name#fuzz_}"
  scratch="$(mktemp -d)"; files="$(mktemp -d)"  # new inputs; the harness's own scratch files ($TMPDIR)
  echo "fuzz: $name, $runs inputs over $corpus"
  if TMPDIR="$files" "$harness" -seed=1 -runs="$runs" -max_total_time=900 -timeout=10 -rss_limit_mb=2048 -artifact_prefix=build-fuzz/artifacts/ \
       "$scratch" "$corpus" > "build-fuzz/$name.log" 2>&1; then
    passed=$((passed + 1)); tail -n 2 "build-fuzz/$name.log"
  else
    failed=$((failed + 1)); tail -n 40 "build-fuzz/$name.log"
    echo "fuzz: $name found a failure: add the input from build-fuzz/artifacts to tests/data as a regression file"
  fi
  rm -rf "$scratch" "$files"
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

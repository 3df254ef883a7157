#!/usr/bin/env bash
# The two entry points of the README.
#   bash scripts/rt.sh demo   set up, build, run the main job on the bundled sample characters
#   bash scripts/rt.sh test   set up, build, run every test
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${RT_BUILD_DIR:-build}"
jobs="$(nproc)"

bash scripts/setup-debian.sh
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

case "${1:-}" in
  demo)
    out="${RT_DEMO_OUT:-$here/demo-output}"
    mkdir -p "$out"
    bash scripts/demo.sh "$build/rigtransfer-cli" resources/samples "$out"
    ;;
  test)
    bash scripts/sanitize.sh "${build}-asan"       # ASan + UBSan variant on the hostile-input suites
    bash scripts/fuzz.sh "${RT_FUZZ_RUNS:-150000}"  # libFuzzer on the marker / project file readers (fixed inputs)
    ctest --test-dir "$build" --output-on-failure -j "$jobs"   # last: its summary closes the run
    ;;
  *)
    echo "usage: bash scripts/rt.sh demo|test" >&2
    exit 64
    ;;
esac

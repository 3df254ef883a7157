#!/usr/bin/env bash
# The AddressSanitizer + UndefinedBehaviorSanitizer variant of CI: builds the core (no GUI) with
# -fsanitize=address,undefined and runs the hostile-input suites. Usage: sanitize.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${1:-build-asan}"
targets=(test_robustness test_io test_io_repairs)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DRT_SANITIZE=ON -DRT_BUILD_GUI=OFF -DRT_BUILD_BENCH=OFF > "$build.configure.log"
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$here/tests/sanitizer/lsan.supp:print_suppressions=0"
ctest --test-dir "$build" --output-on-failure -R "^($(IFS='|'; echo "${targets[*]}"))\$"

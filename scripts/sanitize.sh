#!/usr/bin/env bash
# Builds the whole suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DDECAL_SANITIZE=ON) in build-asan and runs it through CTest. Any sanitizer report
# aborts the process that made it, which fails its test.
#   ASAN_BUILD   build directory (default build-asan)
#   JOBS         parallel jobs (default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${ASAN_BUILD:-build-asan}
JOBS=${JOBS:-$(nproc)}
# Also in effect while the build runs the test binary for test discovery.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
# -O1 -g1: ASan's recommended optimisation, line tables for the reports; with -O2 -g the
# instrumented Eigen-heavy files take three times longer to compile (zhang.cc 119 s vs 39 s).
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DDECAL_SANITIZE=ON >/dev/null
# What the suite runs (the other bench/ helpers are not part of it).
cmake --build "$BUILD" -j"$JOBS" --target decal decal_tests render_charuco accuracy_eval
ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS"

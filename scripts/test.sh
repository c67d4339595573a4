#!/usr/bin/env bash
# Builds decal (Release) and runs the whole test suite through CTest; then a bounded fuzz
# run of the parsers (scripts/fuzz.sh, clang + libFuzzer) and the suite again under
# AddressSanitizer + UndefinedBehaviorSanitizer (scripts/sanitize.sh, build-asan).
# DECAL_TEST_QUICK=1 runs only the Release suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD=${BUILD:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)"
if [ "${DECAL_TEST_QUICK:-0}" != 1 ]; then
  scripts/fuzz.sh
  scripts/sanitize.sh
fi

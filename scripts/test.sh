#!/usr/bin/env bash
# Builds decal (Release) and runs the whole test suite through CTest; then a bounded fuzz
# run of the parsers (scripts/fuzz.sh, clang + libFuzzer) and the suite again under
# AddressSanitizer + UndefinedBehaviorSanitizer (scripts/sanitize.sh, build-asan).
# DECAL_TEST_QUICK=1 runs only the Release suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The README's manual build, word for word (CI runs what a user is told to run); under set -e
# a failure inside an && list does not stop the script, hence the exit.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j"$(nproc)" && ctest --test-dir build -j"$(nproc)" --output-on-failure || exit 1
if [ "${DECAL_TEST_QUICK:-0}" != 1 ]; then
  scripts/fuzz.sh
  scripts/sanitize.sh
fi

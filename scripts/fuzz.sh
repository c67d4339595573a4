#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ with clang (not part of the main gcc build) and runs
# each for a bounded time. Any finding (crash, sanitizer report, leak, an exception other
# than InputError, a timeout) makes libFuzzer exit non-zero, and so this script.
#   FUZZ_SECONDS   time per target (default 20)
#   FUZZ_BUILD     build/work directory (default build-fuzz)
#   FUZZ_SEED      libFuzzer's seed (default 1, so that a test run replays the inputs of the
#                  last one; 0 draws a new seed, for fuzzing in search of new findings)
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${FUZZ_SECONDS:-20}
SEED=${FUZZ_SEED:-1}
OUT=${FUZZ_BUILD:-build-fuzz}
CXX=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++)}
mkdir -p "$OUT"

# The core sources the parsers need, compiled once with the sanitizers (but without the
# fuzzer main), then linked with each target.
FLAGS=(-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
       -fno-sanitize-recover=undefined -I. $(pkg-config --cflags opencv4 eigen3) -DDECAL_VERSION=\"fuzz\")
# the readers: corners.vnl, object points, the calibration YAML (with the camera models it
# names) and the .cameramodel check (its file also writes)
CORE=(core/io/corners_io.cc core/board.cc core/io/object_points.cc core/io/atomic_file.cc core/io/calibration_yaml.cc
      core/io/nesting_depth.cc core/io/yaml_shape.cc core/io/xml_shape.cc core/io/cameramodel_io.cc core/io/output_plan.cc
      core/distinct_inputs.cc core/camera/*.cc)
LIBS=(-lopencv_core -lopencv_imgproc -lopencv_calib3d -lmrcal -ldl)
objs=()
for src in "${CORE[@]}"; do
  obj="$OUT/$(basename "${src%.cc}").o"
  if [ ! -f "$obj" ] || [ "$src" -nt "$obj" ] || [ "${src%.cc}.h" -nt "$obj" ]; then
    "$CXX" "${FLAGS[@]}" -fsanitize=fuzzer-no-link -c "$src" -o "$obj"
  fi
  objs+=("$obj")
done

status=0
for target_src in fuzz/*_fuzz.cc; do
  name=$(basename "${target_src%_fuzz.cc}")
  bin="$OUT/${name}_fuzz"
  "$CXX" "${FLAGS[@]}" -fsanitize=fuzzer "$target_src" "${objs[@]}" -o "$bin" "${LIBS[@]}"
  work="$OUT/corpus-$name"
  mkdir -p "$work"
  echo "fuzz: $name for ${SECONDS_PER_TARGET} s" >&2
  # New inputs go to $work; the committed seeds in fuzz/corpus/$name are only read.
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$bin" -seed="$SEED" -max_total_time="$SECONDS_PER_TARGET" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$OUT/$name-" "$work" "fuzz/corpus/$name" \
      >"$OUT/$name.log" 2>&1; then
    echo "fuzz: $name FOUND A PROBLEM (log: $OUT/$name.log):" >&2
    grep -E 'ERROR|runtime error|SUMMARY|Test unit written|deadly|uncaught' "$OUT/$name.log" | head -20 >&2
    status=1
  else
    grep -E 'stat::number_of_executed_units|cov:' "$OUT/$name.log" | tail -2 | sed "s/^/fuzz: $name: /" >&2
  fi
done
exit $status

#!/usr/bin/env bash
# Two runs of decal calibrate on the same input give byte-identical YAML apart from
# calibration_time, for both methods; and decal batch gives the same YAML with --jobs 1
# and --jobs 2 (process-level parallelism cannot change the numbers; checked with the
# zhang method, the faster one under the sanitizers).
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
BOARD=(--board 8x6 --spacing 20mm)
SIZE=(--image-size 800x600)
"$DECAL" simulate --lens equidistant --fx 450 "${SIZE[@]}" "${BOARD[@]}" --images 8 --test-images 0 \
  --noise 0.3 --outliers 0.02 --seed 5 --out "$T/cam"
strip() { grep -v '^calibration_time:' "$1"; }
for method in decoupled zhang auto; do
  how=(--method "$method")
  [ "$method" = auto ] && how=()  # the default: --model auto
  for run in 1 2; do
    "$DECAL" calibrate --quiet "${how[@]}" --corners "$T/cam/corners.vnl" "${BOARD[@]}" "${SIZE[@]}" \
      -o "$T/$method-$run.yaml"
  done
  grep -q '^calibration_time:' "$T/$method-1.yaml" || fail "$method: no calibration_time key"
  cmp -s <(strip "$T/$method-1.yaml") <(strip "$T/$method-2.yaml") || {
    diff <(strip "$T/$method-1.yaml") <(strip "$T/$method-2.yaml") | head -20 >&2
    fail "$method: two runs differ"
  }
done
# batch: --jobs 1 vs --jobs 2 over three copies of the camera
mkdir -p "$T/sets"
for n in a b c; do cp -r "$T/cam" "$T/sets/$n"; done
"$DECAL" batch --quiet --jobs 1 --method zhang --out-dir "$T/j1" "${BOARD[@]}" "${SIZE[@]}" "$T/sets/a" "$T/sets/b" "$T/sets/c"
"$DECAL" batch --quiet --jobs 2 --method zhang --out-dir "$T/j2" "${BOARD[@]}" "${SIZE[@]}" "$T/sets/a" "$T/sets/b" "$T/sets/c"
for n in a b c; do
  cmp -s <(strip "$T/j1/$n.yaml") <(strip "$T/j2/$n.yaml") || fail "batch $n: --jobs 1 and --jobs 2 differ"
  cmp -s <(strip "$T/j1/$n.yaml") <(strip "$T/zhang-1.yaml") || fail "batch $n differs from calibrate"
done
echo "determinism.sh: ok"

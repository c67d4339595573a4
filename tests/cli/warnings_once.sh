#!/usr/bin/env bash
# A warning of the final solution is printed once, not once per outlier round: a 120 deg
# equidistant lens whose division fit folds at the image corner, with 2 % gross outliers
# (so that the calibration is solved at least twice).
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$DECAL" simulate --lens equidistant --fx 230 --image-size 640x480 --board 11x15 --spacing 19.8mm \
  --images 15 --test-images 0 --noise 0.2 --outliers 0.02 --seed 3 --out "$T/sim" > /dev/null
"$DECAL" calibrate --corners "$T/sim/corners.vnl" --board 11x15 --spacing 19.8mm --image-size 640x480 \
  --method decoupled -o "$T/cal.yaml" > "$T/out.txt" 2> "$T/err.txt" || fail "calibrate: $(cat "$T/err.txt")"
n_rejected=$(awk '/^per_view_outliers:/{f=1} f && /data:/{gsub(/[^0-9 ]/," "); for(i=1;i<=NF;i++) s+=$i; print s; exit}' "$T/cal.yaml")
[ "${n_rejected:-0}" -gt 0 ] || fail "expected outliers to be rejected (re-solved), got ${n_rejected:-none}"
n=$(grep -c "^decal: warning: the division model is not valid" "$T/err.txt" || true)
[ "$n" -eq 1 ] || fail "expected the fold warning once, got $n: $(cat "$T/err.txt")"
"$DECAL" calibrate --quiet --corners "$T/sim/corners.vnl" --board 11x15 --spacing 19.8mm --image-size 640x480 \
  --method decoupled -o "$T/cal2.yaml" 2> "$T/err2.txt"
[ ! -s "$T/err2.txt" ] || fail "--quiet printed: $(cat "$T/err2.txt")"
echo OK

#!/bin/bash
# End to end: decal validate --rig on samples/opencv-stereo (13 stereo pairs, 25 mm squares).
#  1. decal calibrate the pair, then validate it against one mrcal-calibrate-cameras run on the
#     same corners: PASS at the default tolerances, each camera's line and the extrinsic's,
#     and the extrinsic within 0.05 deg and 0.1 mm of mrcal's (measured: 0.019 deg, 0.009 mm).
#  2. a tolerance too tight for that difference -> exit 1.
#  3. bad input (globs of the wrong count) -> exit 2 with one line naming the problem.
set -u
DECAL=$1
SRC=$2
PY=/usr/bin/python3
if ! $PY -c 'import mrcal' 2>/dev/null; then
  echo "SKIP: no mrcal Python under $PY"; exit 0
fi
T=$(mktemp -d /tmp/decal-validate-rig-XXXXXX)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
S=$SRC/samples/opencv-stereo
BOARD=(--board 9x6 --spacing 25mm)
CAMS=(--camera 'left*.jpg' --camera 'right*.jpg')

"$DECAL" calibrate --corners "$S/corners.vnl" "${CAMS[@]}" "${BOARD[@]}" --image-size 640x480 -o "$T/rig.yaml" \
  >"$T/cal.out" 2>&1 || fail "calibrate: $(tail -1 "$T/cal.out")"

# 1. PASS at the defaults.
"$DECAL" validate --rig "$T/rig.yaml" --corners "$S/corners.vnl" "${CAMS[@]}" "${BOARD[@]}" >"$T/out" 2>"$T/err"
rc=$?
cat "$T/out"
[ $rc -eq 0 ] || fail "default tolerances: exit $rc: $(cat "$T/err")"
[ "$(grep -c '^camera [01] .*validate: PASS' "$T/out")" -eq 2 ] || fail "two camera PASS lines expected"
line=$(grep '^extrinsic camera 0 -> 1: PASS' "$T/out") || fail "no extrinsic PASS line"
rot=$(sed -n 's/.*rotation diff \([0-9.]*\) deg.*/\1/p' <<<"$line")
tr=$(sed -n 's/.*translation diff \([0-9.]*\) mm.*/\1/p' <<<"$line")
base=$(sed -n 's/.*baseline decal \([0-9.]*\) mrcal.*/\1/p' <<<"$line")
awk -v r="$rot" -v t="$tr" -v b="$base" 'BEGIN { exit !(r < 0.05 && t < 0.1 && b > 83 && b < 83.4) }' ||
  fail "extrinsic differs from mrcal's: rotation $rot deg, translation $tr mm, baseline $base mm"

# 2. A rotation tolerance below the measured difference fails the gate.
"$DECAL" validate --rig "$T/rig.yaml" --corners "$S/corners.vnl" "${CAMS[@]}" "${BOARD[@]}" \
  --max-rotation-deg 0.0001 >"$T/out2" 2>"$T/err2"
rc=$?
[ $rc -eq 1 ] || fail "tiny --max-rotation-deg: exit $rc, expected 1"
grep -q '^extrinsic camera 0 -> 1: FAIL' "$T/out2" || fail "no extrinsic FAIL line"

# 3. Bad input: one glob for a two-camera rig.
"$DECAL" validate --rig "$T/rig.yaml" --corners "$S/corners.vnl" --camera 'left*.jpg' "${BOARD[@]}" \
  >"$T/out3" 2>"$T/err3"
rc=$?
[ $rc -eq 2 ] || fail "one glob: exit $rc, expected 2"
[ "$(wc -l <"$T/err3")" -eq 1 ] || fail "one glob: expected one line, got: $(cat "$T/err3")"
grep -q 'rig.yaml.*2 cameras but 1 --camera' "$T/err3" || fail "one glob: message: $(cat "$T/err3")"
echo "OK"

#!/usr/bin/env bash
# --board-warp end to end: decal simulate bows the board (truth.yaml says by how much),
# decal calibrate --board-warp recovers it into the YAML (loadable by cv::FileStorage) and
# the report; it refuses --no-refine with one line and exit 2; --method decoupled without the
# flag writes no board_warp key (the default's own choice of the bow: model_auto.sh). On real
# data (samples/fisheye-jy's odd views) OpenCV's rational model with the bow calibrates: its
# numerator and denominator trade off, a singular direction of the covariance that leaves fx, fy,
# cx, cy determined (they once came out as undetermined, exit 3).
set -euo pipefail
DECAL=$1
SRC=${2:?usage: board_warp.sh DECAL_BINARY SOURCE_DIR}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
B=(--board 11x15 --spacing 19.8mm --image-size 640x480)
"$DECAL" simulate --lens stereographic --fx 300 "${B[@]}" --images 15 --test-images 0 --noise 0.1 --seed 2 \
  --board-warp 0.3,-0.5 --out "$T/sim" > /dev/null
grep -q "^board_warp: \[ 2.9999999999999999e-01, -5.0000000000000000e-01 \]" "$T/sim/truth.yaml" ||
  fail "truth.yaml lacks the bow: $(grep board_warp "$T/sim/truth.yaml")"
"$DECAL" calibrate --quiet --corners "$T/sim/corners.vnl" "${B[@]}" --board-warp -o "$T/w.yaml" \
  --report "$T/w.json" || fail "calibrate --board-warp failed"
/usr/bin/python3 - "$T" <<'PYEOF' || exit 1
import sys, json, cv2
t = sys.argv[1]
fs = cv2.FileStorage(t + '/w.yaml', cv2.FILE_STORAGE_READ)
w = fs.getNode('board_warp').mat().ravel()
assert abs(w[0] - 0.3) < 0.03 and abs(w[1] + 0.5) < 0.03, w
assert fs.getNode('camera_matrix').mat().shape == (3, 3)
r = json.load(open(t + '/w.json'))
assert abs(r['board_warp'][0] - w[0]) < 1e-12 and abs(r['board_warp'][1] - w[1]) < 1e-12
print('board bow recovered: %.4f %.4f mm (truth 0.3 -0.5)' % (w[0], w[1]))
PYEOF
"$DECAL" calibrate --quiet --corners "$T/sim/corners.vnl" "${B[@]}" --method decoupled -o "$T/flat.yaml"
! grep -q "^board_warp" "$T/flat.yaml" || fail "board_warp written by --method decoupled without --board-warp"
set +e
"$DECAL" calibrate --quiet --corners "$T/sim/corners.vnl" "${B[@]}" --board-warp --no-refine -o "$T/x.yaml" 2> "$T/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "--board-warp --no-refine: expected exit 2, got $rc"
[ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "expected one stderr line: $(cat "$T/err.txt")"
[ ! -e "$T/x.yaml" ] || fail "an output was written on bad input"
awk '/^#/ {print; next} !($1 in view) {view[$1] = n++} view[$1] % 2 == 1' \
  "$SRC/samples/fisheye-jy/corners.vnl" > "$T/jy-odd.vnl"
"$DECAL" calibrate --quiet --corners "$T/jy-odd.vnl" --board 8x6 --spacing 24.4mm --image-size 1280x800 \
  --method zhang --model opencv8 --board-warp -o "$T/jy.yaml" || fail "opencv8 with the bow on jy's odd views: exit $?"
/usr/bin/python3 - "$T/jy.yaml" <<'PYEOF' || exit 1
import sys, cv2
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
K = fs.getNode('camera_matrix').mat()
assert fs.getNode('nr_of_frames').real() == 17
# the even views' own calibration (and the whole set's) agree within 2 px
assert abs(K[0, 0] - 562.5) < 2 and abs(K[1, 1] - 564.5) < 2 and abs(K[0, 2] - 617.4) < 2, K
assert fs.getNode('avg_reprojection_error').real() < 0.23
PYEOF
echo OK

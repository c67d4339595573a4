#!/usr/bin/env bash
# decal calibrate --images end to end on OpenCV's sample views: RMS < 0.25 px at the images'
# 640x480; --save-corners keeps the detections (calibrating from them gives the same YAML);
# --ros-camera-info loads with a YAML parser and carries the YAML's camera_matrix. Refused
# with exit 2 and no output: mixed image sizes, a disagreeing --image-size, --images with
# --corners, too few boards. decal detect works without --spacing.
set -euo pipefail
DECAL=$1
SRC=$2
IMG=/work/shared/data/opencv-samples-left/original
[ -f "$SRC/samples/opencv-left/original/left01.jpg" ] && IMG="$SRC/samples/opencv-left/original"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
B=(--board 9x6 --spacing 25mm)
cd "$T"
mkdir imgs && cp "$IMG"/left*.jpg imgs/

"$DECAL" calibrate --images imgs/left*.jpg "${B[@]}" -o left.yaml --ros-camera-info ros.yaml \
  --save-corners saved.vnl > out.txt || fail "calibrate --images exited $?"
grep -q '^image_width: 640$' left.yaml && grep -q '^image_height: 480$' left.yaml || fail "image size not 640x480"
rms=$(sed -n 's/^avg_reprojection_error: //p' left.yaml)
awk -v r="$rms" 'BEGIN { exit !(r < 0.25) }' || fail "RMS $rms px >= 0.25"
grep -q '^nr_of_frames: 13$' left.yaml || fail "not 13 views"
/usr/bin/python3 - <<'PYEOF' || fail "ros.yaml check"
import yaml, cv2, numpy as np
r = yaml.safe_load(open('ros.yaml'))
assert (r['image_width'], r['image_height']) == (640, 480)
assert r['camera_name'] == 'left' and r['distortion_model'] == 'rational_polynomial'
fs = cv2.FileStorage('left.yaml', cv2.FILE_STORAGE_READ)
K = fs.getNode('camera_matrix').mat()
D = fs.getNode('distortion_coefficients').mat().ravel()
assert r['camera_matrix']['rows'] == 3 and r['camera_matrix']['cols'] == 3
assert (np.array(r['camera_matrix']['data']).reshape(3, 3) == K).all(), r['camera_matrix']
assert r['distortion_coefficients']['cols'] == 8 and (np.array(r['distortion_coefficients']['data']) == D).all()
assert np.array(r['rectification_matrix']['data']).tolist() == np.eye(3).ravel().tolist()
P = np.array(r['projection_matrix']['data']).reshape(3, 4)
assert (P[:, :3] == K).all() and (P[:, 3] == 0).all()
PYEOF
# the saved detections: the same rows as decal detect (without --spacing) writes
"$DECAL" detect --board 9x6 imgs/left01.jpg imgs/left02.jpg -o two.vnl --quiet || fail "detect without --spacing"
diff <(grep -v '^##' two.vnl) <(grep -v '^##' saved.vnl | head -n 109) > /dev/null || fail "saved corners differ from detect's"
[ "$(grep -vc '^#' saved.vnl)" -eq $((13 * 54)) ] || fail "saved.vnl rows"
"$DECAL" calibrate --corners saved.vnl "${B[@]}" --image-size 640x480 -o again.yaml --quiet
diff <(grep -v calibration_time left.yaml) <(grep -v calibration_time again.yaml) > /dev/null ||
  fail "calibrating from the saved corners gives another YAML"
# a directory gives its images by name (here 4, to stay quick); an agreeing --image-size is accepted
mkdir few && cp imgs/left0[1-4].jpg few/ && touch few/notes.txt
"$DECAL" calibrate --images few "${B[@]}" --image-size 640x480 -o dir.yaml --save-corners few.vnl --quiet
diff <(grep -v '^##' few.vnl | sed 's|^few/||') <(grep -v '^##' saved.vnl | sed 's|^imgs/||' | head -n $((1 + 4 * 54))) \
  > /dev/null || fail "--images DIR: not left01..04 in order"

# batch over a camera folder of images (no corners.vnl): the same YAML as calibrate --images DIR
"$DECAL" batch --out-dir bout "${B[@]}" --save-corners --ros-camera-info --quiet few > /dev/null \
  || fail "batch over an image folder: exit $?"
diff <(grep -v calibration_time dir.yaml) <(grep -v calibration_time bout/few.yaml) > /dev/null \
  || fail "batch over an image folder: YAML differs from calibrate --images"
[ -s bout/few.corners.vnl ] && [ -s bout/few.ros.yaml ] || fail "batch: --save-corners/--ros-camera-info not written"

refused() {  # refused NAME PATTERN ARGS...: exit 2, one line naming PATTERN, no output
  local name=$1 pattern=$2
  shift 2
  set +e
  "$DECAL" calibrate "$@" -o bad.yaml --save-corners bad.vnl > /dev/null 2> err.txt
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat err.txt))"
  grep -q -- "$pattern" err.txt || fail "$name: message lacks '$pattern': $(cat err.txt)"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$name: not one line: $(cat err.txt)"
  [ ! -e bad.yaml ] && [ ! -e bad.vnl ] || fail "$name: an output was written"
}
{ printf 'P5\n64 48\n255\n'; head -c 3072 /dev/zero; } > small.pgm
refused "mixed sizes" "small.pgm: image is 64x48" --images imgs/left01.jpg imgs/left02.jpg small.pgm "${B[@]}" --quiet
refused "--image-size" "disagrees" --images imgs/left01.jpg "${B[@]}" --image-size 640x481
refused "both inputs" "--corners FILE or --images" --images imgs --corners saved.vnl "${B[@]}"
refused "two boards" "found in 2 of 2 images" --images imgs/left01.jpg imgs/left02.jpg "${B[@]}" --quiet
refused "stray argument" "unexpected argument" --corners saved.vnl imgs/left01.jpg "${B[@]}" --image-size 640x480
echo "calibrate_images.sh: ok (RMS $rms px)"

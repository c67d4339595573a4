#!/usr/bin/env bash
# calibrate with several cameras refuses bad input with exit 2 and one line naming the camera,
# frame or file, and writes nothing: a glob matching no image, an image under two globs,
# numbers that pair no images, a camera with too few views, a camera sharing no frame with the
# others, corners of another board, a fixed calibration of another image size.
# Usage: bash rig_bad_input.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
S=$2/samples/opencv-stereo
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$2/tests/support/cli_checks.sh"
B=(--board 9x6 --spacing 25mm --image-size 640x480)
refused() {  # WHAT EXPECTED-TEXT ARGS...
  local what=$1 want=$2
  shift 2
  set +e
  "$DECAL" calibrate "$@" -o "$T/rig.yaml" > "$T/out" 2> "$T/err"
  local rc=$?
  set -e
  [[ $rc == 2 ]] || fail "$what: exit $rc, expected 2 ($(cat "$T/err"))"
  [[ $(wc -l < "$T/err") == 1 ]] || fail "$what: expected one line, got: $(cat "$T/err")"
  grep -qF -- "$want" "$T/err" || fail "$what: '$want' not in: $(cat "$T/err")"
  [[ ! -e "$T/rig.yaml" && ! -e "$T/rig-cam0.yaml" ]] || fail "$what: an output was written"
}
C=(--corners "$S/corners.vnl")
refused "glob matching nothing" "--camera 'top*.jpg': matches no image" "${C[@]}" --camera 'left*.jpg' --camera 'top*.jpg' "${B[@]}"
refused "image under two globs" "image 'left01.jpg' is matched by --camera 'left*.jpg' too" \
  "${C[@]}" --camera 'left*.jpg' --camera '*01.jpg' "${B[@]}"
refused "one camera" "a rig needs two or more" "${C[@]}" --camera 'left*.jpg' "${B[@]}"
# Right images renumbered 21..34: no number pairs.
awk '!/^#/ && $1 ~ /^right/ { n = substr($1, 6, 2) + 20; $1 = "right" n ".jpg" } { print }' "$S/corners.vnl" > "$T/unpaired.vnl"
refused "numbers pair nothing" "the frame numbers pair no images" --corners "$T/unpaired.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}"
# A third camera of two views (right01, right02 renamed side01, side02, x moved by 1e-3 px:
# the very same corners would be refused as one view given twice).
awk '/^# filename/ { print } !/^#/ && ($1 == "right01.jpg" || $1 == "right02.jpg") { sub(/^right/, "side", $1); printf "%s %.17g %s %s\n", $1, $2 + 1e-3, $3, $4 }' "$S/corners.vnl" > "$T/side.vnl"
refused "too few views" "camera side*.jpg: 2 view(s) (frames 1 2)" "${C[@]}" --corners "$T/side.vnl" \
  --camera 'left*.jpg' --camera 'right*.jpg' --camera 'side*.jpg' "${B[@]}"
# A third camera of three views at frames nobody else has.
awk '/^# filename/ { print } !/^#/ && ($1 == "right01.jpg" || $1 == "right02.jpg" || $1 == "right03.jpg") { n = substr($1, 6, 2) + 40; printf "side%d.jpg %.17g %s %s\n", n, $2 + 1e-3, $3, $4 }' \
  "$S/corners.vnl" > "$T/apart.vnl"
refused "no shared frame" "camera side*.jpg shares no frame with camera left*.jpg or a camera joined to it (its frames: 41 42 43)" \
  "${C[@]}" --corners "$T/apart.vnl" --camera 'left*.jpg' --camera 'right*.jpg' --camera 'side*.jpg' "${B[@]}"
awk '!/^#/ && $1 == "left01.jpg" { $1 = "leftx.jpg" } { print }' "$S/corners.vnl" > "$T/nonumber.vnl"
refused "a name without a number" "camera left*.jpg: image 'leftx.jpg' has no frame number between 'left' and '.jpg'" \
  --corners "$T/nonumber.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}"
refused "another board" "$S/corners.vnl" "${C[@]}" --camera 'left*.jpg' --camera 'right*.jpg' --board 8x6 --spacing 25mm --image-size 640x480
refused "image size per camera" "2 values for 3 cameras" "${C[@]}" --corners "$T/side.vnl" --camera 'left*.jpg' --camera 'right*.jpg' \
  --camera 'side*.jpg' --board 9x6 --spacing 25mm --image-size 640x480,640x480
"$DECAL" calibrate --corners "$2/samples/opencv-left/corners.vnl" --board 9x6 --spacing 25mm --image-size 640x480 \
  -o "$T/left.yaml" --quiet
sed -i 's/^image_width: 640/image_width: 800/' "$T/left.yaml"
refused "fixed intrinsics of another size" "--fix-intrinsics: camera right*.jpg: the calibration is for 800x480 images" \
  "${C[@]}" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" --fix-intrinsics 'right*.jpg'="$T/left.yaml"
refused "fixed intrinsics of no camera" "no camera '5'" "${C[@]}" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" \
  --fix-intrinsics 5="$T/left.yaml"
awk '/^#/ || $1 ~ /0[1-5]\.jpg/' "$S/corners.vnl" > "$T/five.vnl"
refused "a cross-validation half too small" "--cross-validate, odd frames: camera left*.jpg: 2 view(s) (frames 2 4)" \
  --corners "$T/five.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" --cross-validate
echo ok

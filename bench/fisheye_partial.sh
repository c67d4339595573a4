#!/bin/bash
# "Real fisheye law, partial boards": a simulated 1280x800 camera whose lens is OpenCV's fisheye
# (Kannala-Brandt) fit of a real camera (samples/fisheye-jy, fitted here by cv::fisheye::calibrate),
# 30 views of a 10x7 board, half of them partly out of frame, sigma 0.2 px; calibrated by decal's
# default, `--method zhang --model opencv8`, `--method zhang --model kannala-brandt` and
# cv::fisheye::calibrate (the last two: the truth's own family),
# each scored by the projection difference to the true lens over the observed region after the
# best rotation (bench/fisheye_partial_eval.cc).
# usage: bench/fisheye_partial.sh [BUILD_DIR] [SEED] [FX MAX_INCIDENCE_DEG]
#   (needs the decal and fisheye_partial_eval targets). FX and MAX_INCIDENCE_DEG: the same law with
#   that focal length (px) and a field stop, e.g. 380 100 for corners up to 100 degrees off the axis;
#   then the law is KB (k1,k2,k3,k4; default: decal's kannala-brandt fit of the BoofCV >= 180 degree
#   fisheye, which stays one-to-one past 100 degrees where the fisheye-jy fit folds near 92).
#   Extra decal calibrate flags for every decal run: DECAL_FLAGS.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(dirname "$here")
build=${1:-$src/build}
seed=${2:-1}
fx=${3:-}
max_inc=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
lens=$("$build/fisheye_partial_eval" --fit-real "$src/samples/fisheye-jy/corners.vnl" --board 8x6 \
       --spacing 0.0244 --image-size 1280x800)
wide=()
if [ -n "$fx" ]; then
  kb=${KB:--0.016881187787615867,0.018541858779441998,-0.0086581702514963652,0.00046160661009222629}
  lens=$(echo "$lens" | sed "s/--fx [^ ]*/--fx $fx/; s/--fy [^ ]*/--fy $fx/; s/--kb [^ ]*/--kb $kb/")
  wide=(--max-incidence-deg "$max_inc")
fi
# shellcheck disable=SC2086
"$build/decal" simulate --lens kannala-brandt $lens "${wide[@]}" --image-size 1280x800 --board 10x7 --spacing 30mm \
  --images 30 --test-images 0 --partial 0.5 --noise 0.2 --seed "$seed" --out "$tmp/sim"
echo "decal simulate --lens kannala-brandt $lens ${wide[*]} --image-size 1280x800 --board 10x7 --spacing 30mm --images 30 --test-images 0 --partial 0.5 --noise 0.2 --seed $seed"
# shellcheck disable=SC2206
common=(--corners "$tmp/sim/corners.vnl" --board 10x7 --spacing 30mm --image-size 1280x800 --quiet ${DECAL_FLAGS:-})
models=()
if "$build/decal" calibrate "${common[@]}" -o "$tmp/default.yaml" 2>"$tmp/err1"; then
  models+=("decal default=$tmp/default.yaml")
else echo "decal default: exit $? ($(tail -1 "$tmp/err1"))"; fi
if "$build/decal" calibrate "${common[@]}" --method zhang --model opencv8 -o "$tmp/zhang8.yaml" 2>"$tmp/err2"; then
  models+=("decal zhang opencv8=$tmp/zhang8.yaml")
else echo "decal zhang opencv8: exit $? ($(tail -1 "$tmp/err2"))"; fi
if "$build/decal" calibrate "${common[@]}" --method zhang --model kannala-brandt -o "$tmp/zhangkb.yaml" 2>"$tmp/err3"; then
  models+=("decal zhang kannala-brandt=$tmp/zhangkb.yaml")
else echo "decal zhang kannala-brandt: exit $? ($(tail -1 "$tmp/err3"))"; fi
"$build/fisheye_partial_eval" --truth "$tmp/sim/truth.yaml" --corners "$tmp/sim/corners.vnl" "${models[@]}"

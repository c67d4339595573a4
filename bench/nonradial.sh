#!/bin/bash
# "A lens no family holds": a simulated 1280x800 decentred fisheye (`decal simulate --lens
# decentred-fisheye`: the kannala-brandt law of the BoofCV >= 180 degree fisheye's fit, f = 380 px,
# with a decentring and thin-prism part on the angle plane, corners to 100 degrees off the axis),
# 30 views of a 10x7 board, half partly out of frame, sigma 0.2 px. Calibrated on the same corners
# by decal's default, `--method zhang --model kannala-brandt`, `--method zhang --model
# kannala-brandt-prism`, and mrcal's splined model (LENSMODEL_SPLINED_STEREOGRAPHIC, mrcal.optimize
# seeded by decal's kannala-brandt fit: bench/nonradial_mrcal.py says why and how);
# then the noise-free floor of each decal family: the same views without noise, fitted the same way.
# Each fit is scored by bench/fisheye_partial_eval: the projection difference to the true lens over
# the observed region after the best rotation (and that tool's cv::fisheye row, which cannot take
# rays past 90 degrees).
# usage: bench/nonradial.sh [BUILD_DIR] [SEEDS]     (SEEDS: comma-separated, default 1,2,3)
#   needs the decal and fisheye_partial_eval targets; mrcal under /usr/bin/python3.
#   LENS_FLAGS overrides the lens's flags (see LENS below).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(dirname "$here")
build=${1:-$src/build}
seeds=${2:-1,2,3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
kb=-0.016881187787615867,0.018541858779441998,-0.0086581702514963652,0.00046160661009222629
LENS=${LENS_FLAGS:---lens decentred-fisheye --fx 380 --fy 380 --principal-point 640.3,398.7 --kb $kb \
--decentring 6e-4,-4e-4 --thin-prism 8e-4,-1e-4,-6e-4,1e-4 --max-incidence-deg 100}
BOARD=(--board 10x7 --spacing 30mm --image-size 1280x800)
echo "lens: decal simulate $LENS ${BOARD[*]} --images 30 --test-images 0 --partial 0.5 --noise 0.2 --seed S"
echo

mrcal_splined() {  # $1 = corners.vnl, $2 = decal's kannala-brandt fit (.yaml, .cameramodel beside it), $3 = output
  /usr/bin/python3 "$here/nonradial_mrcal.py" "$1" "$2" "${2%.yaml}.cameramodel" "$3" >> "$tmp/notes" 2>&1
}

fit() {  # $1 = label, $2 = corners, $3 = output, then decal flags; appends LABEL=OUTPUT to models
  local label=$1 corners=$2 out=$3
  shift 3
  local t0 t1
  t0=$(date +%s.%N)
  # shellcheck disable=SC2068
  if "$build/decal" calibrate --corners "$corners" "${BOARD[@]}" --quiet -o "$out" $@ 2> "$out.err"; then
    t1=$(date +%s.%N)
    models+=("$label=$out")
    printf '%s: %.2f s, %s\n' "$label" "$(echo "$t1 - $t0" | bc)" \
      "$(grep -m1 'distortion_model:' "$out" | sed 's/^ *//')" >> "$tmp/notes"
  else
    echo "$label: exit $? ($(tail -1 "$out.err"))" >> "$tmp/notes"
  fi
}

for seed in ${seeds//,/ }; do
  d=$tmp/s$seed
  # shellcheck disable=SC2086
  "$build/decal" simulate $LENS "${BOARD[@]}" --images 30 --test-images 0 --partial 0.5 --noise 0.2 \
    --seed "$seed" --out "$d/noisy" > /dev/null
  # shellcheck disable=SC2086
  "$build/decal" simulate $LENS "${BOARD[@]}" --images 30 --test-images 0 --partial 0.5 --noise 0 \
    --seed "$seed" --out "$d/clean" > /dev/null
  models=()
  : > "$tmp/notes"
  fit "decal default" "$d/noisy/corners.vnl" "$d/default.yaml"
  fit "decal kannala-brandt" "$d/noisy/corners.vnl" "$d/kb.yaml" --method zhang --model kannala-brandt \
    --cameramodel "$d/kb.cameramodel"
  fit "decal kannala-brandt-prism" "$d/noisy/corners.vnl" "$d/kbp.yaml" --method zhang --model kannala-brandt-prism
  if mrcal_splined "$d/noisy/corners.vnl" "$d/kb.yaml" "$d/splined.cameramodel"; then
    models+=("mrcal splined=$d/splined.cameramodel")
  else echo "mrcal splined: failed" >> "$tmp/notes"; fi
  noisy=("${models[@]}")
  models=()
  fit "floor kannala-brandt" "$d/clean/corners.vnl" "$d/kb0.yaml" --method zhang --model kannala-brandt \
    --cameramodel "$d/kb0.cameramodel"
  fit "floor kannala-brandt-prism" "$d/clean/corners.vnl" "$d/kbp0.yaml" --method zhang --model kannala-brandt-prism
  if mrcal_splined "$d/clean/corners.vnl" "$d/kb0.yaml" "$d/splined0.cameramodel"; then
    models+=("floor mrcal splined=$d/splined0.cameramodel")
  fi
  echo "### seed $seed"
  echo
  "$build/fisheye_partial_eval" --truth "$d/noisy/truth.yaml" --corners "$d/noisy/corners.vnl" "${noisy[@]}" "${models[@]}" 2>&1 |
    grep -v "fisheye_partial_eval: OpenCV" || true  # cv::fisheye cannot start on rays past 90 degrees
  echo
  sed 's/^/    /' "$tmp/notes"
  grep -h "model auto\|^model" "$d"/default.yaml.err 2>/dev/null | sed 's/^/    /' || true
  echo
done

#!/usr/bin/env bash
# End-to-end: the fisheye models on rays beyond kannala-brandt. A simulated double-sphere lens
# (corners past 90 degrees off the axis, boards partly out of frame) calibrated by
# `--method zhang --model double-sphere` recovers fx fy cx cy xi alpha; its YAML reads back
# (`decal map` round-trips), its ROS camera_info is rational_polynomial and its .cameramodel
# LENSMODEL_OPENCV8 (fits: no exact equivalent). The OpenCV-8 fit of so wide a field used to
# exit 3 (invalid between its samples) for about half such lenses. On BoofCV's fisheye corners (to ~93 degrees) eucm calibrates (RMS 0.256 px
# measured), while double-sphere's best fit there is at xi = 0, where its xi aliases with f and
# alpha to first order.
# Usage: bash calibrate_fisheye_models.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: calibrate_fisheye_models.sh DECAL_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "${2:?usage: calibrate_fisheye_models.sh DECAL_BINARY SOURCE_DIR}/tests/support/cli_checks.sh"


# --- a double-sphere lens (near Usenko et al.'s fits) seen to ~117 degrees off the axis
"$DECAL" simulate --lens double-sphere --fx 300 --fy 300.5 --principal-point 620.5,381.9 --ds -0.2,0.589 \
  --image-size 1280x800 --board 10x7 --spacing 30mm --images 20 --test-images 0 --partial 0.5 --noise 0.1 \
  --seed 2 --out "$TMP/sim" || fail "simulate exit $?"
out="$TMP/ds.yaml"
"$DECAL" calibrate --quiet --corners "$TMP/sim/corners.vnl" --board 10x7 --spacing 30mm --image-size 1280x800 \
  --method zhang --model double-sphere -o "$out" --ros-camera-info "$TMP/ds-ros.yaml" \
  --cameramodel "$TMP/ds.cameramodel" || fail "calibrate exit $?"
grep -q '^distortion_model: double-sphere$' "$out" || fail "distortion_model is not double-sphere"
mapfile -t K < <(matrix camera_matrix "$out")
mapfile -t p < <(matrix distortion_params "$out")
mapfile -t inc < <(matrix incidence_range_deg "$out")
below "incidence range (negated)" "-${inc[1]}" -100
[ "${K[1]}" = "0." ] || fail "skew ${K[1]}, expected 0"
near fx "${K[0]}" 300 0.5
near fy "${K[4]}" 300.5 0.5
near cx "${K[2]}" 620.5 0.2
near cy "${K[5]}" 381.9 0.2
near xi "${p[0]}" -0.2 0.003
near alpha "${p[1]}" 0.589 0.002
below RMS "$(scalar avg_reprojection_error "$out")" 0.16
grep -q '^distortion_model: rational_polynomial$' "$TMP/ds-ros.yaml" || fail "ROS camera_info is not rational_polynomial"
grep -q 'LENSMODEL_OPENCV8' "$TMP/ds.cameramodel" && grep -q 'native distortion model double-sphere' "$TMP/ds.cameramodel" ||
  fail ".cameramodel is not the OPENCV8 fit of the double-sphere model"
# the YAML reads back: ideal pixels -> detected -> ideal again
printf '700 400\n1000 150\n' > "$TMP/ideal.txt"
"$DECAL" map --calib "$out" --distort < "$TMP/ideal.txt" > "$TMP/detected.txt" || fail "map --distort exit $?"
"$DECAL" map --calib "$out" --undistort < "$TMP/detected.txt" > "$TMP/back.txt" || fail "map --undistort exit $?"
paste "$TMP/ideal.txt" "$TMP/back.txt" | awk '{ d = ($1 - $3)^2 + ($2 - $4)^2; if (d > 1e-12) exit 1 }' ||
  fail "map round trip: $(paste "$TMP/ideal.txt" "$TMP/back.txt" | tr '\n' ' ')"

# --- BoofCV's fisheye corners (real lens, corners to ~93 degrees)
BOOF=/work/shared/data/boofcv-fisheye-chessboard/corners.vnl
if [ -f "$BOOF" ]; then
  FLAGS=(--corners "$BOOF" --board 4x6 --spacing 1 --units mm --image-size 640x720 --method zhang --quiet)
  "$DECAL" calibrate "${FLAGS[@]}" --model eucm -o "$TMP/boof-eucm.yaml" || fail "eucm on BoofCV: exit $?"
  below "eucm BoofCV RMS" "$(scalar avg_reprojection_error "$TMP/boof-eucm.yaml")" 0.27
  # double-sphere's best fit here is xi = 0, its first-order alias (fx's linear sigma is then
  # singular: the sigma gate passes or exits 3 by rounding), so only an end at xi = 0 is checked
  "$DECAL" calibrate "${FLAGS[@]}" --model double-sphere -o "$TMP/boof-ds.yaml" 2> "$TMP/boof-ds.err"
  rc=$?
  if [ $rc = 0 ]; then
    mapfile -t q < <(matrix distortion_params "$TMP/boof-ds.yaml")
    near "double-sphere BoofCV xi" "${q[0]}" 0 1e-4
  else
    [ $rc = 3 ] && grep -q 'do not determine the camera (fx' "$TMP/boof-ds.err" ||
      fail "double-sphere on BoofCV: exit $rc, $(cat "$TMP/boof-ds.err")"
  fi
else
  echo "calibrate_fisheye_models: $BOOF absent, BoofCV part skipped"
fi
echo "calibrate_fisheye_models: ok (fx ${K[0]} fy ${K[4]} cx ${K[2]} cy ${K[5]}, xi ${p[0]} alpha ${p[1]})"

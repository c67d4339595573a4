#!/usr/bin/env bash
# End-to-end: a simulated Kannala-Brandt lens (OpenCV's fisheye fit of samples/fisheye-jy, boards
# partly out of frame) calibrated by `--method zhang --model kannala-brandt` recovers K and k1..k4,
# writes fisheye_camera_matrix / fisheye_distortion_coefficients equal to K and the native
# parameters, and a ROS camera_info with the equidistant model.
# Usage: bash calibrate_kannala_brandt.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: calibrate_kannala_brandt.sh DECAL_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "${2:?usage: calibrate_kannala_brandt.sh DECAL_BINARY SOURCE_DIR}/tests/support/cli_checks.sh"


"$DECAL" simulate --lens kannala-brandt --fx 558.478 --fy 560.507 --principal-point 620.46,381.94 \
  --kb -0.00146,-0.00330,0.00606,-0.00374 --image-size 1280x800 --board 10x7 --spacing 30mm \
  --images 20 --test-images 0 --partial 0.5 --noise 0.1 --seed 2 --out "$TMP/sim" || fail "simulate exit $?"
out="$TMP/kb.yaml"
"$DECAL" calibrate --quiet --corners "$TMP/sim/corners.vnl" --board 10x7 --spacing 30mm --image-size 1280x800 \
  --method zhang --model kannala-brandt -o "$out" --ros-camera-info "$TMP/kb-ros.yaml" || fail "calibrate exit $?"
mapfile -t K < <(matrix camera_matrix "$out")
mapfile -t FK < <(matrix fisheye_camera_matrix "$out")
mapfile -t k < <(matrix distortion_params "$out")
mapfile -t FD < <(matrix fisheye_distortion_coefficients "$out")
[ "${#FK[@]}" = 9 ] && [ "${#FD[@]}" = 4 ] || fail "fisheye keys missing or of the wrong size"
[ "${K[*]}" = "${FK[*]}" ] || fail "fisheye_camera_matrix ${FK[*]} is not camera_matrix ${K[*]}"
[ "${k[*]}" = "${FD[*]}" ] || fail "fisheye_distortion_coefficients ${FD[*]} are not distortion_params ${k[*]}"
[ "${K[1]}" = "0." ] || fail "skew ${K[1]}, expected 0 (cv::fisheye undistorts without it)"
near fx "${K[0]}" 558.478 0.5
near fy "${K[4]}" 560.507 0.5
near cx "${K[2]}" 620.46 0.5
near cy "${K[5]}" 381.94 0.5
near k1 "${k[0]}" -0.00146 0.003
near k2 "${k[1]}" -0.00330 0.006
grep -q '^distortion_model: equidistant$' "$TMP/kb-ros.yaml" || fail "ROS camera_info is not equidistant"
mapfile -t D < <(matrix distortion_coefficients "$TMP/kb-ros.yaml")
[ "${#D[@]}" = 4 ] || fail "ROS D has ${#D[@]} coefficients, not 4"
near "ROS k1" "${D[0]}" "${k[0]}" 1e-12
near "ROS k4" "${D[3]}" "${k[3]}" 1e-12
echo "calibrate_kannala_brandt: ok (fx ${K[0]} fy ${K[4]} cx ${K[2]} cy ${K[5]}, k ${k[*]})"

#!/usr/bin/env bash
# End-to-end: a lens that sees past 90 degrees. A simulated Kannala-Brandt lens (the law of a real
# >= 180 degree fisheye, samples of BoofCV: one-to-one past 100 degrees) with f = 380 px on
# a 1280x800 imager and a field stop at 100 degrees (boards up to it, partly out of frame) is
# calibrated by `--method zhang --model kannala-brandt` on rays: corners at and past 90 degrees
# are used (incidence range beyond 90), and K comes back within a fraction of a pixel.
# Usage: bash calibrate_past_90.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: calibrate_past_90.sh DECAL_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "${2:?usage: calibrate_past_90.sh DECAL_BINARY SOURCE_DIR}/tests/support/cli_checks.sh"

"$DECAL" simulate --lens kannala-brandt --fx 380 --fy 380 --principal-point 620.46,381.94 \
  --kb -0.016881,0.018542,-0.0086582,0.00046161 --max-incidence-deg 100 --image-size 1280x800 --board 10x7 \
  --spacing 30mm --images 20 --test-images 0 --partial 0.5 --noise 0.2 --seed 1 --out "$TMP/sim" ||
  fail "simulate exit $?"
out="$TMP/kb.yaml"
"$DECAL" calibrate --quiet --corners "$TMP/sim/corners.vnl" --board 10x7 --spacing 30mm --image-size 1280x800 \
  --method zhang --model kannala-brandt -o "$out" || fail "calibrate exit $?"
mapfile -t K < <(matrix camera_matrix "$out")
mapfile -t inc < <(matrix incidence_range_deg "$out")
awk -v m="${inc[1]}" 'BEGIN { exit !(m > 90) }' || fail "incidence range ${inc[*]}: the corners past 90 degrees were not used"
near fx "${K[0]}" 380 0.5
near fy "${K[4]}" 380 0.5
near cx "${K[2]}" 620.46 0.5
near cy "${K[5]}" 381.94 0.5
echo "ok: fx ${K[0]} fy ${K[4]} cx ${K[2]} cy ${K[5]}, incidence up to ${inc[1]} deg"

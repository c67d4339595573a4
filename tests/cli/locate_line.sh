#!/usr/bin/env bash
# End-to-end worked example of `decal locate-line` (paper 2 section IV) with Zhang's camera
# calibrated by `decal calibrate --method zhang --model poly-r-r2`: a camera 1.5 m above the
# ground looking straight down (camera_from_world rvec = (pi, 0, 0), tvec = (0, 0, 1.5)) sees
# the segment A = (0.2, 0.1), B = (-0.3, 0.4) (m); its pixels come from `decal map --distort`
# of the ideal projections. The believed pose is off by the planar motion G = (yaw 7 deg,
# (0.3, -0.2) m): the command must give back yaw 7 deg and the camera shift Rz(-7deg) (0.3, -0.2).
# Usage: bash locate_line.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: locate_line.sh DECAL_BINARY SOURCE_DIR}
SRC=${2:?usage: locate_line.sh DECAL_BINARY SOURCE_DIR}
DATA="$SRC/samples/zhang"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$DECAL" calibrate --quiet --corners "$DATA/corners-16x16.vnl" --board 16x16 --object-points \
  "$DATA/object-points-16x16.txt" --units in --image-size 640x480 --method zhang --model poly-r-r2 \
  -o "$TMP/cal.yaml" || fail "calibrate"
K=($(awk '$1 == "camera_matrix:" { m = 1 } m && /data:/ { sub(/.*\[/, ""); d = 1 } d { gsub(/[],]/, " "); printf "%s ", $0; if (/]/ || NR > 200) exit }' "$TMP/cal.yaml" | tr -d '[]'))
[ ${#K[@]} -ge 6 ] || fail "could not read camera_matrix"
# Ideal pixels of A and B: camera coordinates (X, -Y, 1.5).
awk -v fx="${K[0]}" -v s="${K[1]}" -v cx="${K[2]}" -v fy="${K[4]}" -v cy="${K[5]}" 'BEGIN {
  split("0.2 0.1 -0.3 0.4", p, " ");
  for (i = 1; i <= 3; i += 2) { x = p[i] / 1.5; y = -p[i + 1] / 1.5; printf "%.17g %.17g\n", fx * x + s * y + cx, fy * y + cy } }' \
  >"$TMP/ideal"
"$DECAL" map --calib "$TMP/cal.yaml" --distort <"$TMP/ideal" >"$TMP/pix" || fail "map --distort"
read -r AU AV <<<"$(sed -n 1p "$TMP/pix")"
read -r BU BV <<<"$(sed -n 2p "$TMP/pix")"
# Believed camera_from_world = true * G: rvec = pi (cos(th/2), -sin(th/2), 0), tvec = (gx, -gy, 1.5).
POSE=$(awk 'BEGIN { pi = atan2(0, -1); th = 7 * pi / 180;
  printf "%.17g,%.17g,0,0.3,0.2,1.5", pi * cos(th / 2), -pi * sin(th / 2) }')
"$DECAL" locate-line --calib "$TMP/cal.yaml" --camera-from-world "$POSE" --world 0.2,0.1 -0.3,0.4 \
  --pixels "$AU,$AV" "$BU,$BV" >"$TMP/out.json" || fail "locate-line exit $?"
cat "$TMP/out.json"
get() { sed -n "s/.*\"$1\": \([-0-9.e+]*\).*/\1/p" "$TMP/out.json" | head -1; }
awk -v yaw="$(get yaw_correction_deg)" -v x="$(get x_correction)" -v y="$(get y_correction)" 'BEGIN {
  pi = atan2(0, -1); th = 7 * pi / 180;
  ex = cos(th) * 0.3 + sin(th) * -0.2; ey = -sin(th) * 0.3 + cos(th) * -0.2;   # Rz(-th) (0.3, -0.2)
  d1 = yaw - 7; d2 = x - ex; d3 = y - ey;
  if (d1 < 0) d1 = -d1; if (d2 < 0) d2 = -d2; if (d3 < 0) d3 = -d3;
  exit !(d1 < 1e-6 && d2 < 1e-6 && d3 < 1e-6) }' || fail "wrong correction (expected yaw 7, shift Rz(-7deg)(0.3,-0.2))"

# Errors: malformed numbers and a zero-length segment -> 2; a ray above the horizon -> 3.
"$DECAL" locate-line --calib "$TMP/cal.yaml" --camera-from-world "$POSE" --world 0.2,x -0.3,0.4 \
  --pixels "$AU,$AV" "$BU,$BV" >/dev/null 2>&1
[ $? = 2 ] || fail "malformed --world should exit 2"
"$DECAL" locate-line --calib "$TMP/cal.yaml" --camera-from-world "$POSE" --world 0.2,0.1 0.2,0.1 \
  --pixels "$AU,$AV" "$BU,$BV" >/dev/null 2>&1
[ $? = 2 ] || fail "zero-length segment should exit 2"
"$DECAL" locate-line --calib "$TMP/cal.yaml" --camera-from-world 1.5708,0,0,0,0.5,0 --world 0.2,0.1 -0.3,0.4 \
  --pixels 300,20 "$BU,$BV" >/dev/null 2>"$TMP/err"
[ $? = 3 ] && grep -q "does not meet the ground" "$TMP/err" || fail "ray above the horizon should exit 3"
echo "locate_line: ok"

#!/usr/bin/env bash
# End-to-end: `decal calibrate --method zhang` on Zhang's MSR data (samples/zhang) for the
# three radial models reproduces paper 2 Table II (same tolerances as tests/pinhole/zhang_table2_test.cc:
# J within 0.5 %, alpha beta u0 v0 within 0.2 px, gamma within 0.02, k within 2 %), writes the
# report JSON, the gate --max-rms exits 1 after writing its outputs, and `decal map` round-trips.
# Usage: bash calibrate_zhang.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: calibrate_zhang.sh DECAL_BINARY SOURCE_DIR}
SRC=${2:?usage: calibrate_zhang.sh DECAL_BINARY SOURCE_DIR}
DATA="$SRC/samples/zhang"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$SRC/tests/support/cli_checks.sh"

BOARD=(--board 16x16 --object-points "$DATA/object-points-16x16.txt" --units in --image-size 640x480)

# model J alpha gamma u0 beta v0 k1 k2  (paper 2, Table II)
while read -r model J alpha gamma u0 beta v0 k1 k2; do
  out="$TMP/$model.yaml"
  "$DECAL" calibrate --quiet --corners "$DATA/corners-16x16.vnl" "${BOARD[@]}" --method zhang --model "$model" \
    -o "$out" --report "$TMP/$model.json" || fail "$model: decal calibrate exit $?"
  [ -s "$TMP/$model.json" ] || fail "$model: no report"
  mapfile -t K < <(matrix camera_matrix "$out")
  mapfile -t k < <(matrix distortion_params "$out")
  rms=$(scalar avg_reprojection_error "$out")
  Jgot=$(awk -v r="$rms" 'BEGIN { printf "%.6f", r * r * 1280 }')
  near "$model J" "$Jgot" "$J" 0.005 rel
  near "$model alpha" "${K[0]}" "$alpha" 0.2
  near "$model gamma" "${K[1]}" "$gamma" 0.02
  near "$model u0" "${K[2]}" "$u0" 0.2
  near "$model beta" "${K[4]}" "$beta" 0.2
  near "$model v0" "${K[5]}" "$v0" 0.2
  near "$model k1" "${k[0]}" "$k1" 0.02 rel
  [ "$k2" = 0 ] || near "$model k2" "${k[1]}" "$k2" 0.02 rel
  grep -q '"avg_reprojection_error": ' "$TMP/$model.json" || fail "$model: report lacks avg_reprojection_error"
  grep -q '"rms_px": ' "$TMP/$model.json" || fail "$model: report lacks per-view RMS"
done <<'TABLE'
poly-r2-r4 144.88 832.5010 0.2046 303.9584 832.5309 206.5879 -0.2286 0.1903
poly-r2 148.279 830.7340 0.2167 303.9583 830.7898 206.5692 -0.1984 0
poly-r-r2 145.659 833.6623 0.2074 303.9771 833.6982 206.5520 -0.0215 -0.1565
TABLE

# poly-r2-r4's OpenCV coefficients are its own k1 k2 (exact copy).
mapfile -t c < <(matrix distortion_coefficients "$TMP/poly-r2-r4.yaml")
mapfile -t k < <(matrix distortion_params "$TMP/poly-r2-r4.yaml")
[ "${c[0]}" = "${k[0]}" ] && [ "${c[1]}" = "${k[1]}" ] || fail "poly-r2-r4 opencv coefficients are not a copy"
# poly-r-r2's OpenCV fit: 0.0033 px from the model difference plus what OpenCV's dropping of
# the skew (0.2 px) costs, 0.2 * |y_d| <= 0.07 px.
fitmax=$(scalar opencv_fit_max_px "$TMP/poly-r-r2.yaml")
near "poly-r-r2 opencv fit max" "$fitmax" 0 0.08

# --max-rms gate: exit 1, outputs still written.
"$DECAL" calibrate --quiet --corners "$DATA/corners-16x16.vnl" "${BOARD[@]}" --method zhang -o "$TMP/gate.yaml" \
  --max-rms 0.2 2>"$TMP/gate.err"
rc=$?
[ $rc = 1 ] || fail "--max-rms 0.2: exit $rc, expected 1"
[ -s "$TMP/gate.yaml" ] || fail "--max-rms: YAML not written"
grep -q "quality gate" "$TMP/gate.err" || fail "--max-rms: no message"

# decal map: undistort then distort returns the input (poly-r-r2 analytic inverse).
printf '0 0\n639 479\n320.5 240.25\n100 400\n' >"$TMP/pts"
"$DECAL" map --calib "$TMP/poly-r-r2.yaml" --undistort <"$TMP/pts" >"$TMP/u" || fail "map --undistort"
"$DECAL" map --calib "$TMP/poly-r-r2.yaml" --distort <"$TMP/u" >"$TMP/d" || fail "map --distort"
paste "$TMP/pts" "$TMP/d" | awk '{ d = ($1-$3)^2 + ($2-$4)^2; if (d > 1e-18) { print "round trip", $0; bad = 1 } } END { exit bad }' ||
  fail "map round trip above 1e-9 px"
printf '1 2\nnot a number\n' | "$DECAL" map --calib "$TMP/poly-r-r2.yaml" --distort >"$TMP/o" 2>"$TMP/e"
rc=$?
[ $rc = 2 ] && grep -q "stdin:2:" "$TMP/e" && [ ! -s "$TMP/o" ] || fail "map bad line: exit $rc, $(cat "$TMP/e")"

# Unknown model for zhang: exit 2.
"$DECAL" calibrate --quiet --corners "$DATA/corners-16x16.vnl" "${BOARD[@]}" --method zhang --model rational \
  -o "$TMP/x.yaml" 2>/dev/null
[ $? = 2 ] && [ ! -e "$TMP/x.yaml" ] || fail "--method zhang --model rational should exit 2 without output"
# Degenerate views: CalibIm1 twice (under another name, its x moved by 1e-3 px: the very same
# corners are refused as a view given twice) + CalibIm2 = 2 orientations -> exit 3 naming the
# parallel views, and no output.
{ grep -v '^CalibIm[345]' "$DATA/corners-16x16.vnl"
  grep '^CalibIm1' "$DATA/corners-16x16.vnl" | awk '{ printf "copy %.17g %s %s\n", $2 + 1e-3, $3, $4 }'; } \
  >"$TMP/degenerate.vnl"
"$DECAL" calibrate --quiet --corners "$TMP/degenerate.vnl" "${BOARD[@]}" --method zhang -o "$TMP/deg.yaml" 2>"$TMP/deg.err"
rc=$?
[ $rc = 3 ] && grep -q "parallel to each other: CalibIm1.png, copy" "$TMP/deg.err" && [ ! -e "$TMP/deg.yaml" ] ||
  fail "degenerate views: exit $rc, $(cat "$TMP/deg.err")"
echo "calibrate_zhang: ok"

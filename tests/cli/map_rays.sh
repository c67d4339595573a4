#!/usr/bin/env bash
# End-to-end: `decal map --to-rays` / `--from-rays` on every model of the registry (a YAML per
# model, written here): pixel -> unit ray -> pixel returns the pixel over the image, past 90
# degrees off the axis for the models that see there; `--keep-going` writes 'nan nan nan' for
# the pixels beyond a kannala-brandt law's fold (at 95 degrees) and exits 3 with the count,
# every pixel inside the fold maps; without it the first such pixel is exit 3 naming its line;
# bad values and flags are one line and exit 2.
# Usage: bash map_rays.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: map_rays.sh DECAL_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "${2:?usage: map_rays.sh DECAL_BINARY SOURCE_DIR}/tests/support/cli_checks.sh"

# calib FILE MODEL DOMAIN "PARAMS" [CX,CY]: a plain calibration file for a 640x480 image, f = 250 px
calib() {
  {
    echo '%YAML:1.0'
    echo 'image_width: 640'
    echo 'image_height: 480'
    echo 'camera_matrix: !!opencv-matrix'
    echo '   rows: 3'
    echo '   cols: 3'
    echo '   dt: d'
    echo '   data: [ 250., 0.5, 319.5, 0., 251., 239.5, 0., 0., 1. ]'
    echo "distortion_model: $2"
    echo "distortion_domain: $3"
    echo 'distortion_params: !!opencv-matrix'
    echo '   rows: 1'
    echo "   cols: $(echo "$4" | tr ',' '\n' | wc -l)"
    echo '   dt: d'
    echo "   data: [ $4 ]"
    if [ -n "${5:-}" ]; then
      echo 'distortion_center: !!opencv-matrix'
      echo '   rows: 1'
      echo '   cols: 2'
      echo '   dt: d'
      echo "   data: [ $5 ]"
    fi
  } > "$1"
}
calib "$TMP/division.yaml" division pixel "-0.5, 0.05" "318., 242."
calib "$TMP/rational.yaml" rational pixel \
  "0.02, -0.01, 0.015, 1.0, 0.01, 0.001, -0.012, 0.018, 0.01, -0.008, 1.01, -0.002, -0.25, 0.03, -0.3, 0.02, -0.015, 1.0" \
  "300., 260."
calib "$TMP/poly-r2.yaml" poly-r2 normalized "-0.05"
calib "$TMP/poly-r2-r4.yaml" poly-r2-r4 normalized "-0.05, 0.004"
calib "$TMP/poly-r-r2.yaml" poly-r-r2 normalized "-0.02, -0.03"
calib "$TMP/opencv8.yaml" opencv8 normalized "-0.02, 0.001, 0.0012, -0.0007, 0.0001, 0.05, 0.01, 0.002"
calib "$TMP/kannala-brandt.yaml" kannala-brandt normalized "-0.02, 0.01, -0.004, 0.0005"
calib "$TMP/kannala-brandt-prism.yaml" kannala-brandt-prism normalized \
  "-0.02, 0.01, -0.004, 0.0005, 0.002, -0.001, 0.003, -0.0005, -0.002, 0.0004"
calib "$TMP/double-sphere.yaml" double-sphere normalized "-0.2, 0.6"
calib "$TMP/eucm.yaml" eucm normalized "0.6, 1.1"

# every model named by --model has a file here
models=$("$DECAL" help calibrate | tr -d ' \n' | grep -o -- '--modelauto|[a-z0-9|-]*' | head -1 | cut -d'|' -f2- | tr '|' ' ')
[ -n "$models" ] || fail "no model list in 'decal help calibrate'"
for m in $models; do [ -f "$TMP/$m.yaml" ] || fail "no test calibration for model $m"; done

# a 33x25 grid over the 640x480 image, edges included
awk 'BEGIN { for (y = 0; y <= 480; y += 20) for (x = 0; x <= 640; x += 20) print x - (x == 640), y - (y == 480) }' > "$TMP/grid"
# and beyond it on the row of the principal point, out to 4 focal lengths (past 90 degrees)
awk 'BEGIN { for (x = 650; x <= 1320; x += 10) print x, 239.5 }' > "$TMP/far"
cat "$TMP/grid" "$TMP/far" > "$TMP/points"
for m in $models; do
  "$DECAL" map --calib "$TMP/$m.yaml" --to-rays --keep-going < "$TMP/points" > "$TMP/$m.rays" 2> "$TMP/$m.err"
  rc=$?
  [ $rc = 0 ] || [ $rc = 3 ] || fail "$m --to-rays: exit $rc: $(cat "$TMP/$m.err")"
  awk '$1 != "nan"' "$TMP/$m.rays" > "$TMP/$m.finite"
  [ "$(wc -l < "$TMP/$m.finite")" -ge 600 ] || fail "$m: only $(wc -l < "$TMP/$m.finite") of 893 points map to rays"
  awk '{ n = sqrt($1^2 + $2^2 + $3^2); if (n < 1 - 1e-12 || n > 1 + 1e-12) exit 1 }' "$TMP/$m.finite" ||
    fail "$m: rays are not unit vectors"
  "$DECAL" map --calib "$TMP/$m.yaml" --from-rays < "$TMP/$m.finite" > "$TMP/$m.back" || fail "$m --from-rays: exit $?"
  paste "$TMP/points" "$TMP/$m.rays" | awk '$3 != "nan" { print $1, $2 }' > "$TMP/$m.want"
  paste "$TMP/$m.want" "$TMP/$m.back" | awk '{ d = sqrt(($1 - $3)^2 + ($2 - $4)^2); if (d > w) w = d }
    END { if (w > 1e-7) { print w; exit 1 } }' > "$TMP/$m.worst" || fail "$m: pixel -> ray -> pixel off by $(cat "$TMP/$m.worst") px"
done
# the fisheye models see past 90 degrees (beyond the image's right edge)
for m in kannala-brandt kannala-brandt-prism double-sphere eucm; do
  awk '$3 < 0 { n++ } END { exit !(n > 0) }' "$TMP/$m.finite" || fail "$m: no ray past 90 degrees"
done

# --- a kannala-brandt law that folds at 95 degrees: theta_d = t (1 - t^2 / (3 fold^2)), f = 250 px:
# its image circle has radius 250 * 2/3 * 1.658 = 276.4 px; every pixel inside maps (this grid
# reaches 399 px), the others are nan and the run exits 3 with the count
calib "$TMP/fold.yaml" kannala-brandt normalized "-0.121254, 0, 0, 0"
"$DECAL" map --calib "$TMP/fold.yaml" --to-rays --keep-going < "$TMP/grid" > "$TMP/fold.rays" 2> "$TMP/fold.err"
[ $? = 3 ] || fail "fold: --keep-going with unmappable pixels did not exit 3"
[ "$(wc -l < "$TMP/fold.rays")" = 825 ] || fail "fold: $(wc -l < "$TMP/fold.rays") lines written, expected 825"
[ "$(wc -l < "$TMP/fold.err")" = 1 ] || fail "fold: stderr is not one line: $(cat "$TMP/fold.err")"
paste "$TMP/grid" "$TMP/fold.rays" | awk '{ r = sqrt((($1 - 319.5 - 0.5 * ($2 - 239.5) / 251) / 250)^2 + (($2 - 239.5) / 251)^2) * 250
    if ($3 == "nan") { if (r < 276.3) bad++; nan++ } else { if (r > 276.5) bad++ } }
    END { print nan; exit bad > 0 }' > "$TMP/fold.nan" || fail "fold: a pixel inside the fold's circle does not map (or one outside does)"
grep -q "^decal: $(cat "$TMP/fold.nan") of 825 points are outside the valid domain of model kannala-brandt" "$TMP/fold.err" ||
  fail "fold: count line: $(cat "$TMP/fold.err")"
# without --keep-going: the first unmappable pixel, by its line; nothing on stdout
"$DECAL" map --calib "$TMP/fold.yaml" --to-rays < "$TMP/grid" > "$TMP/o" 2> "$TMP/e"
[ $? = 3 ] && [ ! -s "$TMP/o" ] && grep -q '^decal: numerical failure: stdin:1: (0, 0) is outside the valid domain of model kannala-brandt$' "$TMP/e" ||
  fail "fold without --keep-going: $(cat "$TMP/e")"
# rays past the fold: nan nan
printf '0 0 1\n1 0 -0.2\n1 0 -0.05\n' | "$DECAL" map --calib "$TMP/fold.yaml" --from-rays --keep-going > "$TMP/o" 2> "$TMP/e"
[ $? = 3 ] && [ "$(sed -n 2p "$TMP/o")" = "nan nan" ] && [ "$(sed -n 3p "$TMP/o")" != "nan nan" ] &&
  [ "$(sed -n 1p "$TMP/o")" = "319.5 239.5" ] || fail "fold --from-rays: $(cat "$TMP/o" "$TMP/e")"

# --- bad values and flags: one line, exit 2, nothing on stdout
bad() {  # NAME PATTERN INPUT ARGS...
  local name=$1 pattern=$2 input=$3
  shift 3
  printf "$input" | "$DECAL" map "$@" > "$TMP/o" 2> "$TMP/e"
  local rc=$?
  [ $rc = 2 ] && [ ! -s "$TMP/o" ] && [ "$(wc -l < "$TMP/e")" = 1 ] && grep -q -- "$pattern" "$TMP/e" ||
    fail "$name: exit $rc, stderr $(cat "$TMP/e")"
}
K="--calib $TMP/kannala-brandt.yaml"
bad two_numbers "stdin:2: expected three numbers 'x y z'" '0 0 1\n1 2\n' $K --from-rays
bad zero_ray "stdin:1: the ray (0, 0, 0) has no direction" '0 0 0\n' $K --from-rays --keep-going
bad nan_value "stdin:1: .*not a finite number" 'nan 1\n' $K --to-rays --keep-going
bad three_numbers "stdin:1: expected two numbers 'x y'" '1 2 3\n' $K --to-rays
bad two_modes "give exactly one of --undistort, --distort, --to-rays, --from-rays" '1 2\n' $K --to-rays --from-rays
bad no_mode "give exactly one of" '1 2\n' $K --keep-going
echo "map rays: OK"

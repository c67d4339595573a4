#!/bin/bash
# --model kannala-brandt-prism end to end: `decal simulate --lens decentred-fisheye` (a fisheye
# law not radial about one centre, corners past 90 degrees) calibrated with the model writes its
# name and 10 coefficients (read back by cv::FileStorage), fits to about the noise, and
# kannala-brandt cannot; the simulator's new flags refuse bad values with one line and exit 2.
# usage: calibrate_kannala_brandt_prism.sh DECAL_BINARY SOURCE_DIR
set -u
decal=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

lens=(--lens decentred-fisheye --fx 380 --kb -0.0169,0.0185,-0.0087,0.00046 --decentring 1e-3,-6e-4
      --thin-prism 1e-3,-1e-4,-8e-4,1e-4 --max-incidence-deg 100 --image-size 1280x800 --board 10x7 --spacing 30mm)
"$decal" simulate "${lens[@]}" --images 10 --test-images 0 --partial 0.5 --noise 0.1 --seed 4 --out "$tmp/sim" \
  > /dev/null || fail "simulate exit $?"
grep -q '^thin_prism:' "$tmp/sim/truth.yaml" || fail "truth.yaml has no thin_prism"
common=(--corners "$tmp/sim/corners.vnl" --board 10x7 --spacing 30mm --image-size 1280x800 --quiet --method zhang)
"$decal" calibrate "${common[@]}" --model kannala-brandt-prism -o "$tmp/p.yaml" || fail "prism exit $?"
"$decal" calibrate "${common[@]}" --model kannala-brandt -o "$tmp/k.yaml" || fail "kannala-brandt exit $?"
/usr/bin/python3 - "$tmp/p.yaml" "$tmp/k.yaml" <<'PY' || fail "YAML check"
import sys, cv2
p, k = (cv2.FileStorage(f, cv2.FILE_STORAGE_READ) for f in sys.argv[1:3])
assert p.getNode("distortion_model").string() == "kannala-brandt-prism"
assert p.getNode("distortion_params").mat().size == 10
rp, rk = p.getNode("avg_reprojection_error").real(), k.getNode("avg_reprojection_error").real()
# sigma 0.1 px per coordinate, RMS of |e| = 0.141 px: the model fits to the noise, the radial
# law stays above it
assert rp < 0.1 * 2 ** 0.5 * 1.03 and rk > 1.2 * rp, (rp, rk)
PY
n=0
while read -r extra; do
  n=$((n + 1))
  # shellcheck disable=SC2086
  "$decal" simulate --fx 380 --image-size 1280x800 --board 10x7 --spacing 30mm $extra --out "$tmp/bad$n" 2>"$tmp/err"
  rc=$?
  [ $rc = 2 ] || fail "'$extra' exit $rc, expected 2"
  [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q '^decal: ' "$tmp/err" || fail "'$extra' message: $(cat "$tmp/err")"
  [ -e "$tmp/bad$n" ] && fail "'$extra' created output"
done <<'LIST'
--lens kannala-brandt --thin-prism 1e-3,0,0,0
--lens stereographic --decentring 1e-3,0
--lens decentred-fisheye --thin-prism 1e-3,0,0
--lens decentred-fisheye --decentring 0.5,0
LIST
[ $n = 4 ] || fail "ran $n bad cases"
exit 0

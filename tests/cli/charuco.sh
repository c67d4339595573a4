#!/usr/bin/env bash
# ChArUco boards end to end, on views rendered at test time (render_charuco, next to the decal
# binary: 10x8 squares of 30 mm, 22 mm DICT_4X4_50 markers, a pin-hole of fx 520 with
# k1 = -0.28, k2 = 0.08; 12 views, 3 reaching out of the frame):
# detect -> corners.vnl with "- - -" rows inside full blocks; calibrate --images recovers fx
# within 1 %; another dictionary finds nothing; bad board flags are exit 2.
set -euo pipefail
DECAL=$1
RENDER="$(dirname "$DECAL")/render_charuco"
[ -x "$RENDER" ] || { echo "FAIL: $RENDER not built" >&2; exit 1; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
BOARD=(--board charuco:10x8 --spacing 30mm --marker 22mm)

mkdir "$T/img"
truth_fx=$("$RENDER" "$T/img" | awk '$1=="fx"{print $2}')
[ -n "$truth_fx" ] || fail "render_charuco printed no fx"

# detect: 63 rows (9x7 inner corners) per view; the partial views have missing corners
"$DECAL" detect "${BOARD[@]}" "$T"/img/*.png -o "$T/corners.vnl" 2> "$T/err.txt" || fail "detect exited $?"
for v in "$T"/img/*.png; do
  n=$(grep -c "^$v " "$T/corners.vnl" || true)
  [ "$n" -eq 63 ] || fail "$(basename "$v"): $n rows, expected 63"
done
missing=$(grep -c "^$T/img/view1[0-2].png - - -$" "$T/corners.vnl" || true)
[ "$missing" -ge 30 ] || fail "only $missing '- - -' rows in the partial views"
present=$(awk -v f="$T/img/view11.png" '$1==f && $2!="-"' "$T/corners.vnl" | wc -l)
[ "$present" -ge 8 ] || fail "view11: only $present corners"
# the same file calibrates from --corners
"$DECAL" calibrate --quiet --corners "$T/corners.vnl" "${BOARD[@]}" --image-size 800x600 -o "$T/c.yaml" \
  || fail "calibrate --corners exited $?"

# calibrate from the images: fx within 1 % of the truth
"$DECAL" calibrate --images "$T/img" "${BOARD[@]}" -o "$T/cal.yaml" > "$T/out.txt" || fail "calibrate --images exited $?"
fx=$(awk '/^fx /{print $2}' "$T/out.txt")
awk -v a="$fx" -v b="$truth_fx" 'BEGIN{ d = (a - b) / b; exit !(d < 0.01 && d > -0.01) }' \
  || fail "fx $fx, truth $truth_fx"
grep -q '12 views' "$T/out.txt" || fail "not every view used: $(cat "$T/out.txt")"

# batch forwards the ChArUco flags (a camera folder of the images)
mkdir -p "$T/line/cam1"
cp "$T"/img/*.png "$T/line/cam1/"
"$DECAL" batch --quiet --out-dir "$T/out" "${BOARD[@]}" "$T/line/cam1" > /dev/null || fail "batch exited $?"
bfx=$(awk -F, 'NR==2{print $6}' "$T/out/summary.csv")
awk -v a="$bfx" -v b="$fx" 'BEGIN{ exit !(a - b < 1e-3 && b - a < 1e-3) }' || fail "batch fx $bfx, calibrate's $fx"

# the marker in another unit: the same corners
"$DECAL" detect --board charuco:10x8 --spacing 30mm --marker 2.2cm "$T/img/view10.png" -o "$T/cm.vnl"
"$DECAL" detect "${BOARD[@]}" "$T/img/view10.png" -o "$T/mm.vnl"
cmp -s <(grep -v '^##' "$T/cm.vnl") <(grep -v '^##' "$T/mm.vnl") || fail "--marker 2.2cm differs from 22mm"

# another dictionary: no view found -> warnings, every image "- - -", calibrate refuses (exit 2)
"$DECAL" detect "${BOARD[@]}" --dictionary DICT_5X5_100 "$T"/img/view0[1-3].png -o "$T/none.vnl" 2> "$T/err2.txt" \
  || fail "detect with another dictionary exited $?"
[ "$(grep -c 'ChArUco corners found' "$T/err2.txt")" -eq 3 ] || fail "no warnings: $(cat "$T/err2.txt")"
[ "$(grep -c -- ' - - -$' "$T/none.vnl")" -eq 3 ] || fail "expected 3 'FILE - - -' rows"
set +e
"$DECAL" calibrate --quiet --images "$T"/img/view0[1-3].png "${BOARD[@]}" --dictionary DICT_5X5_100 -o "$T/x.yaml" 2>/dev/null
rc=$?
set -e
[ $rc -eq 2 ] || fail "calibrate without detections: exit $rc, expected 2"

# bad flags: exit 2 with a message naming the flag
expect2() {
  local what=$1; shift
  set +e
  "$DECAL" detect "$@" "$T/img/view01.png" -o "$T/bad.vnl" 2> "$T/bad.txt"
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2"
  grep -q -- "$what" "$T/bad.txt" || fail "$what: message '$(cat "$T/bad.txt")'"
  [ ! -e "$T/bad.vnl" ] || fail "$what: output written"
}
expect2 --marker --board charuco:10x8 --spacing 30mm --marker 30mm
expect2 --marker --board charuco:10x8 --spacing 30mm
expect2 --dictionary --board charuco:10x8 --spacing 30mm --marker 22mm --dictionary DICT_9X9_1
expect2 --dictionary --board charuco:12x10 --spacing 30mm --marker 22mm
expect2 --marker --board 9x6 --spacing 30mm --marker 22mm
expect2 --board --board charuco:2x8 --spacing 30mm --marker 22mm
echo "charuco: OK (fx $fx, truth $truth_fx)"

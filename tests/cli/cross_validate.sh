#!/usr/bin/env bash
# calibrate --cross-validate and the held-out figures: the YAML keys (read by OpenCV's
# cv::FileStorage), the JSON report, the summary line, a planted test outlier excluded and
# counted, too few views refused, and batch's pass-through and summary.csv columns.
# Usage: bash cross_validate.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
BOARD=(--board 8x6 --spacing 20mm)
SIZE=(--image-size 800x600)
"$DECAL" simulate --lens stereographic --fx 320 "${SIZE[@]}" "${BOARD[@]}" --images 12 --test-images 4 \
  --noise 0.2 --seed 3 --out "$T/cam" > /dev/null
# One test corner moved by 8 px: a detector's miss.
awk '!/^#/ && ++n == 20 { $2 += 8 } { print }' "$T/cam/test-corners.vnl" > "$T/test.vnl"
mv "$T/test.vnl" "$T/cam/test-corners.vnl"

"$DECAL" calibrate --corners "$T/cam/corners.vnl" --test-corners "$T/cam/test-corners.vnl" "${BOARD[@]}" "${SIZE[@]}" \
  --cross-validate -o "$T/c.yaml" --report "$T/c.json" > "$T/out.txt" || fail "calibrate --cross-validate exit $?"
grep -q '^cross-validation: halves differ by RMS [0-9.]* px (max [0-9.]*) over the observed region, held-out RMS [0-9.]* px$' \
  "$T/out.txt" || fail "no cross-validation line: $(cat "$T/out.txt")"
grep -q 'test RMS [0-9.]* px (1 outliers excluded; all [0-9.]* px)' "$T/out.txt" || fail "test line: $(cat "$T/out.txt")"

/usr/bin/python3 - "$T/c.yaml" "$T/c.json" <<'PY' || fail "YAML/JSON check"
import cv2, json, math, sys
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
x = fs.getNode("cross_validation")
assert x.isMap(), "no cross_validation map"
d = {k: x.getNode(k).real() for k in ("halves_diff_rms_px", "halves_diff_max_px", "heldout_rms_px")}
# 0.2 px noise, a model that follows the lens: halves within a fraction of a pixel, held-out ~ sqrt(2) sigma
assert 0 < d["halves_diff_rms_px"] < 0.5 and d["halves_diff_rms_px"] <= d["halves_diff_max_px"], d
assert 0.2 < d["heldout_rms_px"] < 0.4, d
test, test_all = fs.getNode("test_reprojection_error").real(), fs.getNode("test_reprojection_error_all").real()
outliers = fs.getNode("test_outliers")
assert outliers.isInt() and int(outliers.real()) == 1, outliers.real()
assert 0.2 < test < 0.4 and test_all > test * 1.2, (test, test_all)
j = json.load(open(sys.argv[2]))
assert j["cross_validation"] == {k: j["cross_validation"][k] for k in d}
for k in d: assert math.isclose(j["cross_validation"][k], d[k], rel_tol=1e-15), k
assert j["test_outliers"] == 1 and math.isclose(j["test_reprojection_error_all"], test_all, rel_tol=1e-15)
PY

# decal's own reader takes the keys back (validate loads the YAML).
"$DECAL" map --calib "$T/c.yaml" --undistort <<< "400 300" > /dev/null || fail "decal cannot read the YAML back"

# Without the flag: no cross_validation key, nothing else changes.
"$DECAL" calibrate --quiet --corners "$T/cam/corners.vnl" "${BOARD[@]}" "${SIZE[@]}" -o "$T/plain.yaml"
grep -q '^cross_validation' "$T/plain.yaml" && fail "cross_validation written without the flag"
diff <(grep -v calibration_time "$T/plain.yaml") \
     <(grep -v 'calibration_time\|^test_\|cross_validation\|halves_diff\|heldout_rms\|the even and odd' "$T/c.yaml") > /dev/null ||
  fail "the main calibration differs with --cross-validate"

# Fewer than 6 views: exit 2 naming the flag.
{ grep '^#' "$T/cam/corners.vnl"; grep -v '^#' "$T/cam/corners.vnl" | awk 'NR <= 5 * 48'; } > "$T/five.vnl"
set +e
"$DECAL" calibrate --quiet --corners "$T/five.vnl" "${BOARD[@]}" "${SIZE[@]}" --cross-validate -o "$T/five.yaml" 2> "$T/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q -- '--cross-validate: needs at least 6 views' "$T/err.txt" || fail "5 views: exit $rc, $(cat "$T/err.txt")"
[ ! -e "$T/five.yaml" ] || fail "output written on error"

"$DECAL" help calibrate > "$T/help.txt"
grep -q -- "--cross-validate" "$T/help.txt" || fail "help calibrate has no --cross-validate"

# batch forwards the flag and summary.csv carries the figures.
"$DECAL" batch --jobs 1 --out-dir "$T/out" "${BOARD[@]}" "${SIZE[@]}" --cross-validate "$T/cam" > /dev/null ||
  fail "batch --cross-validate"
/usr/bin/python3 - "$T/out/summary.csv" "$T/c.yaml" <<'PY' || fail "summary.csv"
import csv, cv2, sys
row = next(csv.DictReader(open(sys.argv[1])))
fs = cv2.FileStorage(sys.argv[2], cv2.FILE_STORAGE_READ)
x = fs.getNode("cross_validation")
for k in ("halves_diff_rms_px", "halves_diff_max_px", "heldout_rms_px"):
    assert abs(float(row[k]) - x.getNode(k).real()) < 1e-9 * x.getNode(k).real(), (k, row[k])
assert row["test_outliers"] == "1" and float(row["test_rms_all_px"]) > float(row["test_rms_px"]), row
PY
echo "cross_validate: ok"

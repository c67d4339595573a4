#!/usr/bin/env bash
# decal batch on three data sets, one broken: the good ones are calibrated, the broken one
# is reported (status, exit code, file:line), summary.csv/json agree with the YAMLs, exit 1.
# A re-run into the same directory with a camera that now fails keeps none of its old
# outputs; calibrate's flags and outputs pass through; every calibrate flag is known to batch.
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
BOARD=(--board 8x6 --spacing 20mm)
SIZE=(--image-size 800x600)
for s in 1 2; do
  "$DECAL" simulate --lens stereographic --fx 320 "${SIZE[@]}" "${BOARD[@]}" --images 8 --test-images 3 \
    --noise 0.2 --seed $s --out "$T/sets/cam$s"
done
rm "$T/sets/cam2/test-corners.vnl"          # optional: cam2 has none
mkdir -p "$T/sets/broken"
# (awk, not head: head would end grep with SIGPIPE, which pipefail turns into a failure)
{ grep '^#' "$T/sets/cam1/corners.vnl"; grep -v '^#' "$T/sets/cam1/corners.vnl" | awk 'NR <= 48'; } > "$T/sets/broken/corners.vnl"
echo "img_x.png 1.0 oops -" >> "$T/sets/broken/corners.vnl"
bad_line=$(wc -l < "$T/sets/broken/corners.vnl")

set +e
"$DECAL" batch --jobs 2 --out-dir "$T/out" "${BOARD[@]}" "${SIZE[@]}" \
  "$T/sets/cam1" "$T/sets/broken" "$T/sets/cam2/" > "$T/out.txt" 2> "$T/err.txt"
rc=$?
set -e
[ $rc -eq 1 ] || fail "exit $rc, expected 1 (one camera failed)"
# not a terminal: only the failure on stderr, one summary line on stdout
[ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "stderr: $(cat "$T/err.txt")"
[ "$(wc -l < "$T/out.txt")" -eq 1 ] && grep -q "3 cameras: 2 ok, 1 failed (bad-input 1)" "$T/out.txt" ||
  fail "no summary line on stdout: $(cat "$T/out.txt")"
grep -q "broken" "$T/err.txt" && grep -q "bad-input" "$T/err.txt" || fail "stderr: $(cat "$T/err.txt")"
for n in cam1 cam2; do
  [ -s "$T/out/$n.yaml" ] || fail "no $n.yaml"
  [ -e "$T/out/$n.log" ] || fail "no $n.log"
done
[ ! -e "$T/out/broken.yaml" ] || fail "broken.yaml written"
ls "$T/out" | grep -q '\.tmp\.' && fail "temporary files left: $(ls "$T/out")"

csv="$T/out/summary.csv"
[ "$(head -1 "$csv")" = "name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error,model,outliers,opencv_fit_rms_px,board_warp_kx,board_warp_ky,uncertainty_median_px,imager_coverage,test_rms_all_px,test_outliers,halves_diff_rms_px,halves_diff_max_px,heldout_rms_px" ] ||
  fail "csv header: $(head -1 "$csv")"
[ "$(wc -l < "$csv")" -eq 4 ] || fail "csv rows: $(cat "$csv")"
[ "$(sed -n 2p "$csv" | cut -d, -f1-3)" = "cam1,ok,0" ] || fail "row cam1: $(sed -n 2p "$csv")"
[ "$(sed -n 3p "$csv" | cut -d, -f1-3)" = "broken,bad-input,2" ] || fail "row broken: $(sed -n 3p "$csv")"
[ "$(sed -n 4p "$csv" | cut -d, -f1-3)" = "cam2,ok,0" ] || fail "row cam2: $(sed -n 4p "$csv")"
sed -n 3p "$csv" | grep -q "corners.vnl:$bad_line" || fail "broken's error does not name corners.vnl:$bad_line: $(sed -n 3p "$csv")"

# Flags and outputs pass through: the per-camera outputs, --focal-weight and --board-warp give
# what calibrate itself gives; outliers and the bow reach the summary.
"$DECAL" simulate --lens stereographic --fx 320 "${SIZE[@]}" "${BOARD[@]}" --images 8 --test-images 0 \
  --noise 0.2 --outliers 0.02 --seed 3 --out "$T/sets/flaky" > /dev/null
PASS=(--focal-weight 1 --board-warp)
"$DECAL" batch --jobs 1 --out-dir "$T/pass" "${BOARD[@]}" "${SIZE[@]}" "${PASS[@]}" --cameramodel --report --plots \
  "$T/sets/flaky" > /dev/null 2> "$T/err.txt" || fail "pass-through batch: $(cat "$T/err.txt")"
for f in flaky.yaml flaky.cameramodel flaky.json flaky-plots/residuals.png; do
  [ -s "$T/pass/$f" ] || fail "no $f: $(ls "$T/pass")"
done
"$DECAL" calibrate --corners "$T/sets/flaky/corners.vnl" "${BOARD[@]}" "${SIZE[@]}" "${PASS[@]}" -o "$T/direct.yaml" --quiet
diff <(grep -v calibration_time "$T/direct.yaml") <(grep -v calibration_time "$T/pass/flaky.yaml") > /dev/null ||
  fail "batch's YAML differs from calibrate's with the same flags"
"$DECAL" calibrate --corners "$T/sets/flaky/corners.vnl" "${BOARD[@]}" "${SIZE[@]}" -o "$T/plain.yaml" --quiet
diff <(grep -v calibration_time "$T/direct.yaml") <(grep -v calibration_time "$T/plain.yaml") > /dev/null &&
  fail "--focal-weight/--board-warp change nothing here: the pass-through check cannot fail"

# JSON agrees with the YAMLs (OpenCV reads them); cam1 has a test RMS, cam2 none
/usr/bin/python3 - "$T/out" "$T/pass" <<'PY' || fail "summary.json check"
import json, sys, cv2, math
out = sys.argv[1]
s = json.load(open(out + "/summary.json"))
assert s["cameras_total"] == 3 and s["cameras_failed"] == 1 and s["jobs"] == 2, s
cams = {c["name"]: c for c in s["cameras"]}
assert [c["name"] for c in s["cameras"]] == ["cam1", "broken", "cam2"]
for n in ("cam1", "cam2"):
    c = cams[n]
    fs = cv2.FileStorage(f"{out}/{n}.yaml", cv2.FILE_STORAGE_READ)
    K = fs.getNode("camera_matrix").mat()
    rms = fs.getNode("avg_reprojection_error").real()
    for key, v in (("fx", K[0, 0]), ("fy", K[1, 1]), ("cx", K[0, 2]), ("cy", K[1, 2]), ("rms_px", rms),
                   ("opencv_fit_rms_px", fs.getNode("opencv_fit_rms_px").real())):
        assert abs(c[key] - v) <= 1e-8 * max(1, abs(v)), (n, key, c[key], v)
    assert c["model"] == fs.getNode("distortion_model").string() == "division", c
    assert c["outliers"] == 0 and c["board_warp"] is None, c
    assert c["status"] == "ok" and c["exit_code"] == 0 and c["error"] == "" and c["seconds"] > 0
assert cams["cam1"]["test_rms_px"] is not None and cams["cam1"]["test_rms_px"] > 0
assert cams["cam2"]["test_rms_px"] is None
b = cams["broken"]
assert b["status"] == "bad-input" and b["exit_code"] == 2 and b["rms_px"] is None and "corners.vnl" in b["error"]
assert b["model"] is None and b["outliers"] is None and b["opencv_fit_rms_px"] is None
# the pass-through run: outliers and the bow reach the summary
out = sys.argv[2]
c = json.load(open(out + "/summary.json"))["cameras"][0]
fs = cv2.FileStorage(out + "/flaky.yaml", cv2.FILE_STORAGE_READ)
outliers = int(fs.getNode("per_view_outliers").mat().sum())
warp = fs.getNode("board_warp").mat().ravel()
assert outliers > 0 and c["outliers"] == outliers, (c["outliers"], outliers)
assert all(abs(a - b) < 1e-9 for a, b in zip(c["board_warp"], warp)), (c["board_warp"], warp)
assert json.load(open(out + "/flaky.json"))["avg_reprojection_error"] == fs.getNode("avg_reprojection_error").real()
PY

# Re-run into the same directory with that camera now broken: none of its outputs stay,
# and its row has no numbers (they were the old run's).
cp "$T/sets/broken/corners.vnl" "$T/sets/flaky/corners.vnl"
set +e
"$DECAL" batch --jobs 1 --out-dir "$T/pass" "${BOARD[@]}" "${SIZE[@]}" "${PASS[@]}" --cameramodel --report --plots \
  "$T/sets/flaky" > /dev/null 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || fail "now-broken camera: exit $rc"
left=$(cd "$T/pass" && ls | grep -v -e '^flaky\.log$' -e '^summary\.' || true)
[ -z "$left" ] || fail "stale outputs of the now-broken camera: $left"
[ "$(sed -n 2p "$T/pass/summary.csv" | cut -d, -f1-9)" = "flaky,bad-input,2,,,,,," ] ||
  fail "stale numbers: $(sed -n 2p "$T/pass/summary.csv")"

# Every flag of calibrate is known to batch (forwarded, or batch's own): none silently missing.
for f in $("$DECAL" help calibrate | sed -n '/^usage:/,/^$/p' | grep -o -- '--[a-z][a-z-]*' | sort -u); do
  "$DECAL" help batch | grep -Eq -- "$f([^a-z-]|\$)" || fail "calibrate's $f is unknown to 'decal help batch'"
done

# --quiet: the same single error line; a missing directory is a failed camera, not a stop
set +e
"$DECAL" batch --quiet --jobs 1 --out-dir "$T/out2" "${BOARD[@]}" "${SIZE[@]}" "$T/sets/cam1" "$T/nosuch" > "$T/out2.txt" 2> "$T/err2.txt"
rc=$?
set -e
[ $rc -eq 1 ] || fail "missing dir: exit $rc"
[ "$(wc -l < "$T/err2.txt")" -eq 1 ] && grep -q nosuch "$T/err2.txt" || fail "missing dir stderr: $(cat "$T/err2.txt")"
[ ! -s "$T/out2.txt" ] || fail "--quiet printed: $(cat "$T/out2.txt")"
[ -s "$T/out2/cam1.yaml" ] || fail "cam1 not calibrated next to a missing dir"

# on a terminal (script(1) gives one): the progress line, done/total and failures
if command -v script >/dev/null; then
  script -qec "'$DECAL' batch --jobs 2 --out-dir '$T/out3' ${BOARD[*]} ${SIZE[*]} '$T/sets/cam1' '$T/sets/broken' '$T/sets/cam2'" \
    /dev/null < /dev/null > "$T/tty.txt" 2>&1 || true
  grep -q '3/3 done, 1 failed' "$T/tty.txt" || fail "no progress line on a terminal: $(cat -v "$T/tty.txt")"
  grep -q 'ETA' "$T/tty.txt" || fail "no ETA on a terminal: $(cat -v "$T/tty.txt")"
fi

# usage errors: exit 2
set +e
"$DECAL" batch "${BOARD[@]}" "${SIZE[@]}" "$T/sets/cam1" 2>/dev/null; r1=$?
"$DECAL" batch --out-dir "$T/o3" "${BOARD[@]}" "${SIZE[@]}" "$T/sets/cam1" "$T/sets/cam1/" 2>/dev/null; r2=$?
"$DECAL" batch --out-dir "$T/o4" --jobs 0 "${BOARD[@]}" "${SIZE[@]}" "$T/sets/cam1" 2>/dev/null; r3=$?
"$DECAL" batch --out-dir "$T/o5" "${BOARD[@]}" "${SIZE[@]}" 2>/dev/null; r4=$?
"$DECAL" batch --out-dir "$T/o6" -o x.yaml "${BOARD[@]}" "${SIZE[@]}" "$T/sets/cam1" 2>/dev/null; r5=$?
set -e
[ "$r1$r2$r3$r4$r5" = "22222" ] || fail "usage errors gave $r1 $r2 $r3 $r4 $r5"
echo "batch.sh: ok"

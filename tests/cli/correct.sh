#!/bin/bash
# decal correct end to end: paper and projective corrections of simulated corners write a
# corners.vnl of the same shape and a report whose J decreased; bad usage exits 2 and
# fronto-parallel views exit 3, both without output files.
# usage: correct.sh DECAL_BINARY SOURCE_DIR
set -u
decal=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3

board=(--board 11x15 --spacing 19.8mm)
"$decal" simulate --lens stereographic --fx 250 --image-size 640x480 "${board[@]}" --images 6 --test-images 0 \
  --noise 0.1 --seed 3 --out "$tmp/sim" || fail "simulate exit $?"
base=(correct --corners "$tmp/sim/corners.vnl" "${board[@]}" --image-size 640x480 --quiet)

"$decal" "${base[@]}" --correction paper -o "$tmp/paper.vnl" --report "$tmp/paper.json" || fail "paper exit $?"
[ "$(grep -vc '^#' "$tmp/paper.vnl")" = 990 ] || fail "paper.vnl row count"
"$decal" "${base[@]}" --correction paper -o "$tmp/paper2.vnl" || fail "paper second run exit $?"
cmp -s "$tmp/paper.vnl" "$tmp/paper2.vnl" || fail "two paper runs on the same input differ"
grep -q '^# filename x y level$' "$tmp/paper.vnl" || fail "no mrcal legend"
$py - "$tmp/paper.json" <<'PY' || fail "paper report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["correction"] == "paper" and r["views"] == 6, r
assert r["cai_points"] + r["moved_points"] == 990, r
assert r["cai_radius_px"] > 0 and r["iterations"] > 0 and r["seconds"] > 0
assert r["focal_estimated"] is True and len(r["focal_history"]) >= 1
for t in ("cross_ratio", "straight", "vanishing", "horizon", "focal", "total"):
    assert t in r["objective_before"] and t in r["objective_after"], t
assert r["objective_after"]["total"] < 0.1 * r["objective_before"]["total"], r
PY

"$decal" "${base[@]}" --correction paper --focal 250 --cai-deg 20 -o "$tmp/paperf.vnl" --report "$tmp/paperf.json" ||
  fail "paper --focal exit $?"
$py -c "import json,sys,math; r=json.load(open(sys.argv[1])); assert r['focal_estimated'] is False and r['focal_px']==[250,250]; assert abs(r['cai_radius_px']-250*math.tan(math.radians(20)))<1e-9, r" \
  "$tmp/paperf.json" || fail "paper --focal report"

"$decal" "${base[@]}" -o "$tmp/proj.vnl" --report "$tmp/proj.json" || fail "projective exit $?"
[ "$(grep -vc '^#' "$tmp/proj.vnl")" = 990 ] || fail "proj.vnl row count"
$py -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['correction']=='projective'; assert r['objective_after']['straight'] < 1e-6" \
  "$tmp/proj.json" || fail "projective report"

# --focal-weight (J_FL regulariser of the projective correction): runs, moves the points a
# little (not at all with 0), bad values and the paper correction exit 2 with one line.
"$decal" "${base[@]}" --focal-weight 0 -o "$tmp/projw0.vnl" || fail "--focal-weight 0 exit $?"
cmp -s "$tmp/proj.vnl" "$tmp/projw0.vnl" || fail "--focal-weight 0 differs from the default"
"$decal" "${base[@]}" --focal-weight 1 -o "$tmp/projw1.vnl" --report "$tmp/projw1.json" || fail "--focal-weight 1 exit $?"
[ "$(grep -vc '^#' "$tmp/projw1.vnl")" = 990 ] || fail "projw1.vnl row count"
cmp -s "$tmp/proj.vnl" "$tmp/projw1.vnl" && fail "--focal-weight 1 changed nothing"
$py -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['correction']=='projective'; assert r['objective_after']['straight'] < 1e-6" \
  "$tmp/projw1.json" || fail "--focal-weight 1 report"
for bad in -1 nan abc; do
  "$decal" "${base[@]}" --focal-weight "$bad" -o "$tmp/bad.vnl" 2>"$tmp/err"
  rc=$?
  [ $rc = 2 ] || fail "--focal-weight $bad: exit $rc, expected 2"
  [ "$(wc -l <"$tmp/err")" = 1 ] || fail "--focal-weight $bad: not a one-line error: $(cat "$tmp/err")"
done
grep -q "focal-weight" "$tmp/err" || fail "error does not name --focal-weight: $(cat "$tmp/err")"
"$decal" "${base[@]}" --correction paper --focal-weight 1 -o "$tmp/bad.vnl" 2>/dev/null
[ $? = 2 ] || fail "--focal-weight with --correction paper not exit 2"
"$decal" calibrate --corners "$tmp/sim/corners.vnl" "${board[@]}" --image-size 640x480 --quiet --focal-weight 1 \
  -o "$tmp/calw1.yaml" || fail "calibrate --focal-weight 1 exit $?"
[ -s "$tmp/calw1.yaml" ] || fail "calibrate --focal-weight 1 wrote no YAML"
"$decal" calibrate --corners "$tmp/sim/corners.vnl" "${board[@]}" --image-size 640x480 --quiet --focal-weight -1 \
  -o "$tmp/bad.yaml" 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "calibrate --focal-weight -1: exit $rc, expected 2"
[ "$(wc -l <"$tmp/err")" = 1 ] || fail "calibrate --focal-weight -1: not a one-line error: $(cat "$tmp/err")"
[ -e "$tmp/bad.yaml" ] && fail "calibrate wrote output on bad usage"

"$decal" "${base[@]}" --correction foo -o "$tmp/bad.vnl" 2>/dev/null; [ $? = 2 ] || fail "--correction foo not exit 2"
"$decal" "${base[@]}" --cai-deg 20 -o "$tmp/bad.vnl" 2>/dev/null; [ $? = 2 ] || fail "--cai-deg with projective not exit 2"
"$decal" "${base[@]}" --correction paper --cai-deg 95 -o "$tmp/bad.vnl" 2>/dev/null; [ $? = 2 ] || fail "--cai-deg 95 not exit 2"
[ -e "$tmp/bad.vnl" ] && fail "output written on bad usage"

"$decal" simulate --lens stereographic --fx 750 --image-size 640x480 "${board[@]}" --images 4 --test-images 0 \
  --tilt-range 0,0.2 --seed 3 --out "$tmp/flat" || fail "simulate flat exit $?"
"$decal" correct --corners "$tmp/flat/corners.vnl" "${board[@]}" --image-size 640x480 --correction paper \
  -o "$tmp/flat.vnl" --report "$tmp/flat.json" 2>"$tmp/err"
rc=$?
[ $rc = 3 ] || fail "fronto-parallel views: exit $rc, expected 3"
grep -q "degenerate" "$tmp/err" || fail "no 'degenerate' in: $(cat "$tmp/err")"
[ -e "$tmp/flat.vnl" ] && fail "output written on a numerical failure"
"$decal" correct --corners "$tmp/flat/corners.vnl" "${board[@]}" --image-size 640x480 --correction paper \
  --focal 750 -o "$tmp/flat.vnl" 2>"$tmp/err"
rc=$?
[ $rc = 3 ] || fail "fronto-parallel views with --focal: exit $rc, expected 3"
grep -q "degenerate" "$tmp/err" || fail "no 'degenerate' in: $(cat "$tmp/err")"
[ -e "$tmp/flat.vnl" ] && fail "output written on a numerical failure"
"$decal" correct --corners "$tmp/flat/corners.vnl" "${board[@]}" --image-size 640x480 --focal-weight 1 \
  -o "$tmp/flat.vnl" 2>"$tmp/err"
rc=$?
[ $rc = 3 ] || fail "fronto-parallel views with --focal-weight 1: exit $rc, expected 3"
grep -q "degenerate" "$tmp/err" || fail "no 'degenerate' in: $(cat "$tmp/err")"
[ -e "$tmp/flat.vnl" ] && fail "output written on a numerical failure"
ls "$tmp" | grep -q tmp && fail "temporary file left behind"
exit 0

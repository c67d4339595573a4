#!/usr/bin/env bash
# Projection uncertainty and coverage from the CLI: the YAML keys, fewer views -> larger
# uncertainty, the report and the plot, the gates (exit 1 after writing), the .cameramodel's
# valid_intrinsics_region read by mrcal, and batch's summary columns.
set -euo pipefail
DECAL=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
ARGS=(--board 9x6 --spacing 25mm --image-size 640x480)
ALL=$SRC/samples/opencv-left/corners.vnl
# the first 6 views (54 rows each) of the 13
{ grep '^#' "$ALL"; grep -v '^#' "$ALL" | awk 'NR <= 6 * 54'; } > "$T/six.vnl"

"$DECAL" calibrate --corners "$ALL" "${ARGS[@]}" -o "$T/all.yaml" --quiet --report "$T/all.json" \
  --plots "$T/plots" --cameramodel "$T/all.cameramodel"
"$DECAL" calibrate --corners "$T/six.vnl" "${ARGS[@]}" -o "$T/six.yaml" --quiet
[ -s "$T/plots/uncertainty.png" ] || fail "no uncertainty.png"

/usr/bin/python3 - "$T" <<'PY' || fail "YAML/report/cameramodel check"
import sys, json, cv2, mrcal
t = sys.argv[1]
def key(path, k):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    n = fs.getNode(k)
    return n.mat().ravel() if n.isMap() else n.real()
u13, u6 = key(f"{t}/all.yaml", "projection_uncertainty_px"), key(f"{t}/six.yaml", "projection_uncertainty_px")
print("13 views", u13, "6 views", u6)
assert len(u13) == 3 and 0 < u13[0] and u13[1] <= u13[2], u13
assert u6[1] > u13[1], (u6, u13)
cov = key(f"{t}/all.yaml", "imager_coverage")
inc = key(f"{t}/all.yaml", "incidence_range_deg")
print("coverage", cov, "incidence", inc)
assert 0.3 < cov < 1 and len(inc) == 2 and 0 <= inc[0] < inc[1] < 60, (cov, inc)
r = json.load(open(f"{t}/all.json"))
assert r["projection_uncertainty_px"] == list(u13) and r["imager_coverage"] == cov
m = r["uncertainty_map"]
assert m["nx"] == 30 and m["ny"] == 23 and len(m["sigma_px"]) == 23
region = mrcal.cameramodel(f"{t}/all.cameramodel").valid_intrinsics_region()
print("valid region", region.shape)
assert region.shape[0] >= 4 and region.shape[1] == 2 and (region[0] == region[-1]).all()
assert (region.tolist() == m["valid_intrinsics_region"])
PY

median=$(/usr/bin/python3 -c "import cv2,sys; fs = cv2.FileStorage(sys.argv[1], 0); print(repr(float(fs.getNode('projection_uncertainty_px').mat().ravel()[1])))" "$T/all.yaml")
# gates: exit 1, outputs written
gate() {
  rm -f "$T/g.yaml"
  set +e
  "$DECAL" calibrate --corners "$ALL" "${ARGS[@]}" -o "$T/g.yaml" --quiet "$@" 2> "$T/g.err"
  local rc=$?
  set -e
  echo $rc
}
[ "$(gate --max-uncertainty 0.0001)" = 1 ] || fail "--max-uncertainty 0.0001 did not fail the gate"
[ -s "$T/g.yaml" ] || fail "gate: YAML not written"
grep -q "max-uncertainty" "$T/g.err" || fail "gate message: $(cat "$T/g.err")"
[ "$(gate --max-uncertainty 100)" = 0 ] || fail "--max-uncertainty 100 failed"
[ "$(gate --min-coverage 0.99)" = 1 ] || fail "--min-coverage 0.99 did not fail the gate"
grep -q "min-coverage" "$T/g.err" || fail "gate message: $(cat "$T/g.err")"
[ "$(gate --min-coverage 0.1)" = 0 ] || fail "--min-coverage 0.1 failed"
[ "$(gate --min-coverage 1.5)" = 2 ] || fail "--min-coverage 1.5 accepted"

# batch forwards the gates and gives the columns
mkdir -p "$T/sets/left" "$T/sets/six"
cp "$ALL" "$T/sets/left/corners.vnl"
cp "$T/six.vnl" "$T/sets/six/corners.vnl"
set +e
"$DECAL" batch --jobs 1 --out-dir "$T/out" "${ARGS[@]}" --max-uncertainty "$median" "$T/sets/left" "$T/sets/six" > /dev/null 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || fail "batch exit $rc, expected 1 (six fails the gate)"
/usr/bin/python3 - "$T/out/summary.csv" <<'PY' || fail "summary columns"
import csv, sys
rows = {r["name"]: r for r in csv.DictReader(open(sys.argv[1]))}
keys = list(rows["left"].keys())
assert keys[keys.index("uncertainty_median_px") + 1] == "imager_coverage", keys
assert rows["left"]["status"] == "ok" and rows["six"]["status"] == "gate-failed", rows
assert float(rows["six"]["uncertainty_median_px"]) > float(rows["left"]["uncertainty_median_px"]) > 0
assert 0 < float(rows["six"]["imager_coverage"]) <= float(rows["left"]["imager_coverage"]) <= 1
PY
echo "uncertainty.sh: OK"

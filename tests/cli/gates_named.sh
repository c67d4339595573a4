#!/usr/bin/env bash
# Every failed quality gate named on stderr, one line each (exit 1, outputs written), and the
# stdout summary's lines with the figures the gates judge.
set -euo pipefail
DECAL=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
ARGS=(--corners "$SRC/samples/opencv-left/corners.vnl" --board 9x6 --spacing 25mm --image-size 640x480 --method decoupled)

set +e
"$DECAL" calibrate "${ARGS[@]}" -o "$T/a.yaml" --max-rms 0.0001 --max-uncertainty 100 --min-coverage 0.99 \
  > "$T/out" 2> "$T/err"
rc=$?
set -e
[ $rc -eq 1 ] || fail "exit $rc, expected 1: $(cat "$T/err")"
[ -s "$T/a.yaml" ] || fail "YAML not written"
[ "$(grep -c '^decal: quality gate failed: ' "$T/err")" = 2 ] || fail "not two gate lines: $(cat "$T/err")"
grep -q '^decal: quality gate failed: RMS .* > --max-rms 0.0001 px (outputs written)$' "$T/err" || fail "rms line: $(cat "$T/err")"
grep -q '^decal: quality gate failed: imager coverage .* < --min-coverage 0.99 (outputs written)$' "$T/err" ||
  fail "coverage line: $(cat "$T/err")"
grep -q 'max-uncertainty' "$T/err" && fail "a passed gate named: $(cat "$T/err")"
# the lines after the camera line: the median 1-sigma and the coverage the gates judged
grep -Eq '^projection uncertainty: median [0-9.]+ px \(centre [0-9.]+, max [0-9.]+\) over the observed region; valid-intrinsics region [0-9.]+ % of the image \(1-sigma < noise [0-9.]+ px\)$' "$T/out" ||
  fail "uncertainty line: $(cat "$T/out")"
grep -Eq '^coverage: imager 0\.[0-9]+ of the cells with a projection, incidence [0-9.]+ to [0-9.]+ deg$' "$T/out" ||
  fail "coverage line: $(cat "$T/out")"
/usr/bin/python3 - "$T" <<'PY' || fail "stdout figures differ from the YAML's"
import sys, re, cv2
t = sys.argv[1]
out = open(f"{t}/out").read()
fs = cv2.FileStorage(f"{t}/a.yaml", cv2.FILE_STORAGE_READ)
u = fs.getNode("projection_uncertainty_px").mat().ravel()
cov = fs.getNode("imager_coverage").real()
m = float(re.search(r"median ([0-9.]+) px", out).group(1))
c = float(re.search(r"coverage: imager ([0-9.]+)", out).group(1))
assert abs(m - u[1]) < 1e-4 and abs(c - cov) < 0.005, (m, u, c, cov)
PY
echo "gates_named.sh: OK"

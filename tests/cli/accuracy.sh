#!/bin/bash
# The accuracy harness scores the truth itself as zero, and runs end to end on OpenCV.
#   1. bench/accuracy_eval on the true model (a centred stereographic lens with fx != fy is
#      exactly mrcal's LENSMODEL_STEREOGRAPHIC) with the true poses and noise-free corners:
#      every column 0.000.
#   2. bench/accuracy.sh --tools opencv on the stereographic f=750 sigma=0.1 case: a full table
#      row whose test-vs-noise-free RMS is below 0.06 px and whose test-vs-observed RMS is the
#      2-D noise floor sqrt(2) * 0.1 within 10%.
# usage: accuracy.sh DECAL_BINARY SOURCE_DIR
set -u
decal=$1 src=$2
eval_bin=$(dirname "$decal")/accuracy_eval
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$eval_bin" ] || fail "no $eval_bin"
/usr/bin/python3 -c 'import cv2, mrcal' 2>/dev/null || { echo "accuracy.sh: no python3 cv2/mrcal, skipped"; exit 0; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$decal" simulate --lens stereographic --fx 750 --fy 745 --principal-point 318,243 --image-size 640x480 \
  --board 11x15 --spacing 19.8mm --images 4 --test-images 2 --out "$tmp/s" || fail "simulate"
/usr/bin/python3 - "$tmp/s/truth.yaml" "$tmp/true.cameramodel" "$tmp/true.poses" <<'PY' || fail "truth model"
import sys, cv2
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
intr = [fs.getNode(k).real() for k in ("fx", "fy", "cx", "cy")]
with open(sys.argv[2], "w") as f:
    f.write("{'lensmodel': 'LENSMODEL_STEREOGRAPHIC', 'intrinsics': [%s], 'extrinsics': [0,0,0,0,0,0], "
            "'imagersize': [640, 480]}\n" % ", ".join("%.17g" % v for v in intr))
views = fs.getNode("train_views")
with open(sys.argv[3], "w") as f:
    for i in range(views.size()):
        v = views.at(i)
        vals = list(v.getNode("rvec").mat().ravel()) + list(v.getNode("tvec").mat().ravel())
        f.write("%s %s\n" % (v.getNode("name").string(), " ".join("%.17g" % x for x in vals)))
PY
row=$("$eval_bin" --truth "$tmp/s/truth.yaml" --model "$tmp/true.cameramodel" --poses "$tmp/true.poses" \
      --test-corners "$tmp/s/test-corners.vnl" --label truth) || fail "accuracy_eval exit $?"
[ "$row" = "| truth | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 |" ] ||
  fail "the truth does not score zero: $row"

out=$(bash "$src/bench/accuracy.sh" --build "$(dirname "$decal")" --tools opencv --noise 0.1) ||
  fail "accuracy.sh exit $?"
echo "$out"
line=$(echo "$out" | grep '^| opencv |') || fail "no opencv row"
test_nf=$(echo "$line" | awk -F'|' '{print $9}')
test_obs=$(echo "$line" | awk -F'|' '{print $10}')
awk -v a="$test_nf" -v b="$test_obs" 'BEGIN { exit !(a > 0 && a < 0.06 && b > 0.127 && b < 0.156) }' ||
  fail "opencv test RMS $test_nf (noise-free) $test_obs (observed) out of range"
echo "accuracy.sh: all checks passed"

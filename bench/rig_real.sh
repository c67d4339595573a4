#!/usr/bin/env bash
# Rig calibration on real stereo pairs: decal's held-out epipolar error on each half (train on
# the frames at even positions, score on the odd ones, and back: --cross-validate), the halves'
# rig difference, the full-data baseline, beside the anchors' published figures (read from the
# data folders' READMEs); then whole-process time against OpenCV (two calibrateCamera + one
# stereoCalibrate in cv2) and mrcal-calibrate-cameras on the same corners.
# Usage: bench/rig_real.sh [DECAL_BINARY] [DATA_DIR]   (defaults build/decal, /work/shared/data)
set -euo pipefail
DECAL=${1:-build/decal}
DATA=${2:-/work/shared/data}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# name | folder | board | spacing (mm) | focal guess | pair ids
SETS=("opencv-samples-stereo|9x6|25|535|01 02 03 04 05 06 07 08 09 11 12 13 14"
      "boofcv-stereo-bumblebee2-chess|4x6|30|525|01 02 03 04 05 06 07 08 09 10 11")

published() {  # README TOOL-PREFIX: "trained-on-even held-out, trained-on-odd held-out" and |dT|
  awk -F'|' -v tool="$2" '
    $2 ~ "^ *" tool " *$" && $3 ~ /even/ { e = $8 } $2 ~ "^ *" tool " *$" && $3 ~ /odd/ { o = $8 }
    $2 ~ "^ *" tool " *$" && NF == 7 { dt = $4 }
    END { gsub(/ /, "", e); gsub(/ /, "", o); gsub(/ /, "", dt); printf "%s / %s px, |T_even - T_odd| %s mm", e, o, dt }' "$1"
}

seconds() { /usr/bin/time -f %e -o "$T/time" "$@" > /dev/null 2>&1 || { echo "FAILED: $*" >&2; return 1; }; cat "$T/time"; }

for set in "${SETS[@]}"; do
  IFS='|' read -r name board mm focal ids <<< "$set"
  D=$DATA/$name
  W=${board%x*}; H=${board#*x}
  echo "== $name ($board, $mm mm)"
  "$DECAL" calibrate --corners "$D/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' --board "$board" \
    --spacing "${mm}mm" --image-size 640x480 --cross-validate -o "$T/rig.yaml" > "$T/out.txt"
  /usr/bin/python3 - "$T/rig.yaml" <<'PY'
import cv2, numpy as np, sys
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
x = fs.getNode("cross_validation")
c1 = fs.getNode("cam1")
s = c1.getNode("extrinsics_sigma").mat().reshape(2)
print("decal: held-out epipolar (train even -> odd / odd -> even) %.3f / %.3f px; halves differ by %.4f deg, |T_even - T_odd| %.3f mm"
      % (x.getNode("even_on_odd_epipolar_px").real(), x.getNode("odd_on_even_epipolar_px").real(),
         x.getNode("rotation_deg").real(), x.getNode("translation").real()))
print("decal (all pairs): baseline %.3f mm (1-sigma %.3f mm, rotation 1-sigma %.4f deg), RMS cam0 %.4f cam1 %.4f px, joint %.4f px"
      % (c1.getNode("baseline").real(), s[1], s[0], fs.getNode("cam0").getNode("rms").real(), c1.getNode("rms").real(),
         fs.getNode("rms").real()))
PY
  grep '^cam[01]\|^worst' "$T/out.txt" | sed 's/^/  /'
  echo "mrcal OPENCV8 (README):              $(published "$D/README.md" 'mrcal OPENCV8')"
  echo "OpenCV rational, joint (README):     $(published "$D/README.md" 'OpenCV rational, joint')"
  echo "OpenCV fisheye, joint (README):      $(published "$D/README.md" 'OpenCV fisheye, joint')"

  # Speed: whole processes on all pairs.
  td=$(seconds "$DECAL" calibrate --corners "$D/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' --board "$board" \
    --spacing "${mm}mm" --image-size 640x480 -o "$T/speed.yaml" --quiet)
  cat > "$T/cv.py" <<PY
import cv2, numpy as np
rows = [l.split() for l in open("$D/corners.vnl") if not l.startswith("#")]
pts = {}
for n, x, y, _ in rows: pts.setdefault(n, []).append((float(x), float(y)))
ids = "$ids".split()
obj = [np.array([[c * $mm, r * $mm, 0] for r in range($H) for c in range($W)], np.float32)] * len(ids)
L = [np.array(pts["left%s.jpg" % i], np.float32) for i in ids]
R = [np.array(pts["right%s.jpg" % i], np.float32) for i in ids]
_, K1, D1, _, _ = cv2.calibrateCamera(obj, L, (640, 480), None, None)
_, K2, D2, _, _ = cv2.calibrateCamera(obj, R, (640, 480), None, None)
cv2.stereoCalibrate(obj, L, R, K1, D1, K2, D2, (640, 480), flags=cv2.CALIB_USE_INTRINSIC_GUESS)
PY
  tc=$(seconds /usr/bin/python3 "$T/cv.py")
  mkdir -p "$T/mrcal"
  tm=$(cd "$D" && seconds mrcal-calibrate-cameras --corners-cache corners.vnl --lensmodel LENSMODEL_OPENCV8 --focal "$focal" \
    --object-spacing "$mm" --object-width-n "$W" --object-height-n "$H" --imagersize 640 480 --outdir "$T/mrcal" \
    'left*.jpg' 'right*.jpg')
  awk -v d="$td" -v c="$tc" -v m="$tm" 'BEGIN {
    printf "time (whole process, all pairs): decal %.2f s, OpenCV %.2f s, mrcal %.2f s; decal/OpenCV %.2f, decal/mrcal %.2f\n",
           d, c, m, d / c, d / m }'
  echo
done

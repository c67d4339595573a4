#!/usr/bin/env bash
# The exports' fit errors (decal calibrate's "export ..." lines: RMS and max px over the observed
# region) on OpenCV's fisheye test corners (jy), BoofCV's >= 180 degree fisheye and a simulated
# double-sphere lens, for the default and each --for, next to the RMS that OpenCV's own
# calibrations with the same laws (cv2.fisheye.calibrate, calibrateCamera rational) and mrcal's
# LENSMODEL_OPENCV8 reach on the same corners. The ROS file is read back by cv2 the way ROS's
# image_geometry reads it (projectPoints / undistortPoints against decal's own model, decal map)
# at the corners, a check of ros_fit_max_px.
# Usage: bash bench/export_error.sh [DECAL_BINARY]   (from the source dir; /usr/bin/python3 with cv2)
set -u
DECAL=${1:-build/decal}
DATA=${DATA:-/work/shared/data}
HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

"$DECAL" simulate --lens double-sphere --ds -0.2,0.6 --fx 330 --image-size 1280x800 --board 10x7 --spacing 30mm \
  --images 15 --test-images 0 --max-incidence-deg 100 --partial 0.5 --noise 0.2 --seed 7 --out "$T/ds" > /dev/null ||
  { echo "simulate failed"; exit 1; }

# name corners W H spacing(m) unit-spacing image_w image_h mrcal_focal
CASES=(
  "jy $DATA/opencv-fisheye-jy-left/corners.vnl 8 6 0.0244 24.4mm 1280 800 560"
  "boofcv-180 $DATA/boofcv-fisheye-chessboard/corners.vnl 4 6 1 1mm 640 720 200"
  "ds-sim $T/ds/corners.vnl 10 7 0.030 30mm 1280 800 330"
)
echo "decal $("$DECAL" --version | cut -d' ' -f2), OpenCV $(/usr/bin/python3 -c 'import cv2; print(cv2.__version__)'), mrcal $(dpkg-query -W -f='${Version}' mrcal 2>/dev/null)"
for c in "${CASES[@]}"; do
  read -r name corners W H sm spacing iw ih focal <<<"$c"
  echo "== $name: $(grep -v '^#' "$corners" | awk '{print $1}' | uniq | wc -l) views, ${W}x${H}, ${iw}x${ih}"
  grep -v '^#' "$corners" | awk '$2 != "-" {print $2, $3}' > "$T/px.txt"
  for for in "" ros opencv opencv-fisheye mrcal; do
    args=(calibrate --corners "$corners" --board "${W}x${H}" --spacing "$spacing" --image-size "${iw}x${ih}"
          -o "$T/o.yaml" --ros-camera-info "$T/o.ros.yaml" --cameramodel "$T/o.cameramodel")
    [ -n "$for" ] && args+=(--for "$for")
    label=${for:-default}
    "$DECAL" "${args[@]}" > "$T/out.txt" 2> "$T/err.txt"
    rc=$?
    if [ "$rc" != 0 ]; then
      echo "-- $label: exit $rc $(tail -1 "$T/err.txt")"
      continue
    fi
    echo "-- $label: $(head -1 "$T/out.txt" | sed 's/^[^:]*: //'); $(grep '^RMS' "$T/out.txt" | cut -d, -f1)"
    grep -E '^(export|--for)' "$T/out.txt" | sed 's/^/   /'
    grep -c 'warning: .* is off by' "$T/err.txt" | sed 's/^/   warnings: /'
    # image_geometry's reading of the ROS file at the corners
    if "$DECAL" map --calib "$T/o.yaml" --undistort < "$T/px.txt" > "$T/ideal.txt" 2> /dev/null; then
      /usr/bin/python3 - "$T" <<'PY'
import sys, cv2, numpy as np, yaml
t = sys.argv[1]
ros = yaml.safe_load(open(t + '/o.ros.yaml'))
K = np.array(ros['camera_matrix']['data']).reshape(3, 3)
D = np.array(ros['distortion_coefficients']['data'])
fs = cv2.FileStorage(t + '/o.yaml', cv2.FILE_STORAGE_READ)
Kn = fs.getNode('camera_matrix').mat()
q = np.loadtxt(t + '/px.txt'); ideal = np.loadtxt(t + '/ideal.txt')
x = (np.linalg.inv(Kn) @ np.c_[ideal, np.ones(len(ideal))].T).T
if ros['distortion_model'] == 'equidistant':
    p, _ = cv2.fisheye.projectPoints(x.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
    u = cv2.fisheye.undistortPoints(q.reshape(-1, 1, 2), K, D)
else:
    p, _ = cv2.projectPoints(x, np.zeros(3), np.zeros(3), K, D)
    u = cv2.undistortPoints(q.reshape(-1, 1, 2), K, D)
fwd = np.linalg.norm(p.reshape(-1, 2) - q, axis=1)
inv = np.linalg.norm((u.reshape(-1, 2) - x[:, :2] / x[:, 2:]) * K[0, 0], axis=1)
print('   cv2 read-back of the ROS file (%s) at the %d corners: projectPoints max %.3f px, undistortPoints max %.3f px (on the plane, x fx)'
      % (ros['distortion_model'], len(q), fwd.max(), inv.max()))
PY
    else
      echo "   (decal map cannot take every corner: no cv2 read-back)"
    fi
  done
  /usr/bin/python3 "$HERE/export_error_baselines.py" "$corners" "$W" "$H" "$sm" "$iw" "$ih" | sed 's/^/   /'
  mr=$(cd "$T" && /usr/bin/mrcal-calibrate-cameras --corners-cache "$corners" --focal "$focal" --object-spacing "$sm" \
       --object-width-n "$W" --object-height-n "$H" --imagersize "$iw" "$ih" --outdir "$T" \
       --lensmodel LENSMODEL_OPENCV8 '*' 2>&1 | grep -i 'RMS reprojection error' | tail -1)
  echo "   mrcal LENSMODEL_OPENCV8: ${mr:-fails}"
done

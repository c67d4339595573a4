#!/bin/bash
# Size and time of `decal undistort --maps` per format for a 6016x4016 camera (the size of
# mrcal's D750 + Samyang 12 mm data set): a plain calibration file with a kannala-brandt lens
# of that camera's fit (fx 2073, k1..k4 of decal's fit of those corners) is written here, then
# each format is timed (wall and CPU, /usr/bin/time) and its size printed, next to OpenCV's
# cv::fisheye maps of the same camera written by cv::FileStorage; the .bin and .yaml.gz are
# checked against the .yaml (cv::FileStorage and the numpy reader of docs/formats.md).
#
# usage: bench/maps_format.sh [--build DIR] [--formats yaml,yaml.gz,bin] [--keep DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(dirname "$here")
build=$src/build formats=yaml,yaml.gz,bin keep=
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2 ;; --formats) formats=$2 ;; --keep) keep=$2 ;;
    *) echo "maps_format.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
T=${keep:-$(mktemp -d)}
mkdir -p "$T"
[ -n "$keep" ] || trap 'rm -rf "$T"' EXIT
cat > "$T/cal.yaml" <<'YAML'
%YAML:1.0
image_width: 6016
image_height: 4016
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2073.4835, 0., 3002.4442, 0., 2077.6957, 1996.1974, 0., 0., 1. ]
distortion_model: kannala-brandt
distortion_domain: normalized
distortion_params: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ 3.9755028379246687e-02, 5.9982890904296217e-03, 2.9507155960852112e-03, -1.1047395814840668e-03 ]
YAML
echo "| --maps | size, MB | wall, s | CPU, s |"
echo "|---|---|---|---|"
for f in ${formats//,/ }; do
  /usr/bin/time -f "%e %U %S" -o "$T/time.$f" "$build/decal" undistort --calib "$T/cal.yaml" --fov-deg 120 \
    --maps "$T/maps.$f" --quiet
  read -r wall user sys < "$T/time.$f"
  size=$(stat -c %s "$T/maps.$f")
  awk -v f="$f" -v s="$size" -v w="$wall" -v u="$user" -v y="$sys" \
    'BEGIN { printf "| `maps.%s` | %.1f | %.1f | %.1f |\n", f, s / 1e6, w, u + y }'
done
# OpenCV on the same camera: cv::fisheye (the kannala-brandt law) maps for decal's new
# camera matrix, written by cv::FileStorage to .yaml.gz (its own gzip writer), and their
# difference to decal's maps
if [ -f "$T/maps.bin" ]; then
  /usr/bin/python3 - "$T" <<'PY'
import sys, time, cv2, numpy as np
d = sys.argv[1]
raw = open(d + '/maps.bin', 'rb').read()
w, h = np.frombuffer(raw, '<u4', 2, 12)
new_K = np.frombuffer(raw, '<f8', 9, 24).reshape(3, 3)
map1, map2 = np.frombuffer(raw, '<f4', 2 * w * h, 96).reshape(2, h, w)
fs = cv2.FileStorage(d + '/cal.yaml', cv2.FILE_STORAGE_READ)
K, D = fs.getNode('camera_matrix').mat(), fs.getNode('distortion_params').mat().reshape(4, 1)
cv2.setNumThreads(1)
t0, c0 = time.time(), time.process_time()
m1, m2 = cv2.fisheye.initUndistortRectifyMap(K, D, np.eye(3), new_K, (int(w), int(h)), cv2.CV_32FC1)
t1, c1 = time.time(), time.process_time()
out = cv2.FileStorage(d + '/opencv.yaml.gz', cv2.FILE_STORAGE_WRITE)
out.write('map1', m1); out.write('map2', m2); out.release()
t2, c2 = time.time(), time.process_time()
import os
print('| OpenCV: `cv2.fisheye.initUndistortRectifyMap` | | %.1f | %.1f |' % (t1 - t0, c1 - c0))
print('| OpenCV: + `cv2.FileStorage` `.yaml.gz` | %.1f | %.1f | %.1f |' % (os.path.getsize(d + '/opencv.yaml.gz') / 1e6, t2 - t0, c2 - c0))
ok = (map1 >= 0) & (m1 >= 0) & (map1 < w - 1) & (map2 < h - 1)
print('decal vs cv::fisheye maps, where both are inside the image: max %.2g px over %d pixels' %
      (max(np.abs(map1 - m1)[ok].max(), np.abs(map2 - m2)[ok].max()), ok.sum()))
PY
fi
# the formats hold the same maps
if [ -f "$T/maps.yaml" ]; then
  /usr/bin/python3 - "$T" "$formats" <<'PY'
import sys, cv2, numpy as np
d, formats = sys.argv[1], sys.argv[2].split(',')
fs = cv2.FileStorage(d + '/maps.yaml', cv2.FILE_STORAGE_READ)
ref = fs.getNode('map1').mat(), fs.getNode('map2').mat()
if 'yaml.gz' in formats:
    gz = cv2.FileStorage(d + '/maps.yaml.gz', cv2.FILE_STORAGE_READ)
    assert all(np.array_equal(a, b) for a, b in zip(ref, (gz.getNode('map1').mat(), gz.getNode('map2').mat())))
if 'bin' in formats:
    raw = open(d + '/maps.bin', 'rb').read()
    w, h = np.frombuffer(raw, '<u4', 2, 12)
    maps = np.frombuffer(raw, '<f4', 2 * w * h, 96).reshape(2, h, w)
    assert all(np.array_equal(a, b) for a, b in zip(ref, maps))
print('the formats hold the same maps')
PY
fi

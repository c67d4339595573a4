#!/bin/bash
# Size and time of `decal undistort --maps` per format for a 6016x4016 camera (the size of
# mrcal's D750 + Samyang 12 mm data set): a plain calibration file with a kannala-brandt lens
# of that camera's fit (fx 2073, k1..k4 of decal's fit of those corners) is written here, then
# each format is timed (wall and CPU, /usr/bin/time) and its size printed, and the .bin and
# .yaml.gz are checked against the .yaml (cv::FileStorage and the numpy reader of
# docs/formats.md).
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

#!/usr/bin/env bash
# decal undistort --maps in its compressed and binary forms: FILE.yaml.gz and FILE.xml.gz are
# gzip that cv::FileStorage reads back to exactly the maps of FILE.yaml; FILE.bin read by the
# numpy lines of docs/formats.md gives exactly those maps and new_camera_matrix; other names are
# refused (exit 2, one line) and a refused run leaves an existing maps file as it was.
# Usage: bash undistort_maps_formats.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: undistort_maps_formats.sh DECAL_BINARY SOURCE_DIR}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "${2:?usage: undistort_maps_formats.sh DECAL_BINARY SOURCE_DIR}/tests/support/cli_checks.sh"
cd "$T"
cat > cal.yaml <<'YAML'
%YAML:1.0
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 120., 0., 159.5, 0., 121., 119.5, 0., 0., 1. ]
distortion_model: kannala-brandt
distortion_domain: normalized
distortion_params: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -0.02, 0.01, -0.004, 0.0005 ]
YAML
for f in yaml yaml.gz xml.gz bin; do
  "$DECAL" undistort --calib cal.yaml --fov-deg 100 --maps "m.$f" > "out.$f" 2> err || fail "--maps m.$f: $(cat err)"
  grep -q "^maps -> m.$f$" "out.$f" || fail "--maps m.$f: summary $(cat "out.$f")"
done
/usr/bin/python3 - <<'PY' || fail "the maps files differ"
import cv2, numpy as np
def storage(path):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    return fs.getNode('map1').mat(), fs.getNode('map2').mat(), fs.getNode('new_camera_matrix').mat()
ref = storage('m.yaml')
assert ref[0].shape == (240, 320) and ref[0].dtype == np.float32
for path in ['m.yaml.gz', 'm.xml.gz']:
    assert open(path, 'rb').read(2) == b'\x1f\x8b', path
    got = storage(path)
    assert all(np.array_equal(a, b) for a, b in zip(ref, got)), path
raw = open('m.bin', 'rb').read()
assert raw[:8] == b'DECALMAP' and np.frombuffer(raw, '<u4', 1, 8)[0] == 1
w, h = np.frombuffer(raw, '<u4', 2, 12)
K = np.frombuffer(raw, '<f8', 9, 24).reshape(3, 3)
map1, map2 = np.frombuffer(raw, '<f4', 2 * w * h, 96).reshape(2, h, w)
assert len(raw) == 96 + 8 * w * h
assert np.array_equal(map1, ref[0]) and np.array_equal(map2, ref[1]) and np.array_equal(K, ref[2])
assert (map1 == -1).any() == (ref[0] == -1).any()
PY
# refusals: one line, exit 2, nothing written or changed
cp m.bin kept.bin
for name in m.bin.gz m.txt m.gz; do
  "$DECAL" undistort --calib cal.yaml --fov-deg 100 --maps "$name" > o 2> e
  rc=$?
  [ $rc = 2 ] && [ "$(wc -l < e)" = 1 ] && grep -q "must end in" e && [ ! -e "$name" ] ||
    fail "--maps $name: exit $rc, $(cat e)"
done
"$DECAL" undistort --calib cal.yaml --fov-deg 200 --maps kept.bin > o 2> e
[ $? = 2 ] && cmp -s m.bin kept.bin || fail "a refused run changed the existing maps file"
echo "undistort maps formats: OK"

#!/usr/bin/env bash
# decal undistort end to end: images of the input size in their own format; --maps loads with
# cv::FileStorage (new_camera_matrix, map1/map2 CV_32FC1), agrees with `decal map --distort`
# to 0.01 px, and cv::remap with it reproduces the undistorted image exactly; --alpha 1
# keeps more of the image than the default 0; a lens whose model folds inside the image needs
# --fov-deg; refusals exit 2 with one line and write nothing.
set -euo pipefail
DECAL=$1
SRC=$2
IMG=/work/shared/data/opencv-samples-left/original
[ -f "$SRC/samples/opencv-left/original/left01.jpg" ] && IMG="$SRC/samples/opencv-left/original"
CORNERS=$SRC/samples/opencv-left/corners.vnl
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$T"
"$DECAL" calibrate --corners "$CORNERS" --board 9x6 --spacing 25mm --image-size 640x480 -o left.yaml --quiet
mkdir in && cp "$IMG/left02.jpg" in/
wide_fx=$("$DECAL" undistort --calib left.yaml --out-dir wide --alpha 1 in/left02.jpg | sed -n 's/^new_camera_matrix: fx \([0-9.]*\).*/\1/p')
/usr/bin/python3 - "$DECAL" "$IMG" "$wide_fx" <<'PYEOF' || fail "maps check"
import sys, subprocess, cv2, numpy as np
decal, img, wide_fx = sys.argv[1], sys.argv[2], float(sys.argv[3])
cv2.imwrite('in/left01.png', cv2.imread(img + '/left01.jpg', cv2.IMREAD_GRAYSCALE))
run = lambda *args, **kw: subprocess.run([decal] + list(args), capture_output=True, text=True, check=True, **kw).stdout
summary = run('undistort', '--calib', 'left.yaml', '--out-dir', 'out', '--maps', 'maps.yaml', 'in/left01.png',
              'in/left02.jpg')
assert 'new_camera_matrix: fx' in summary, summary
run('undistort', '--calib', 'left.yaml', '--maps', 'fov.xml', '--fov-deg', '70', '--quiet')
def load(path):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    m1, m2, Kn = fs.getNode('map1').mat(), fs.getNode('map2').mat(), fs.getNode('new_camera_matrix').mat()
    assert m1.dtype == np.float32 and m2.dtype == np.float32 and m1.shape == (480, 640) == m2.shape
    assert Kn.shape == (3, 3)
    return m1, m2, Kn
cal = cv2.FileStorage('left.yaml', cv2.FILE_STORAGE_READ)
K = cal.getNode('camera_matrix').mat()
worst = 0
for path in ['maps.yaml', 'fov.xml']:
    m1, m2, Kn = load(path)
    rng = np.random.default_rng(7)
    uv = np.c_[rng.integers(0, 640, 200), rng.integers(0, 480, 200)]
    uv = np.r_[uv, [[0, 0], [639, 479], [0, 479], [639, 0], [320, 240]]]
    ideal = (K @ np.linalg.inv(Kn) @ np.c_[uv, np.ones(len(uv))].T).T[:, :2]
    out = run('map', '--calib', 'left.yaml', '--distort', input=''.join('%.17g %.17g\n' % (x, y) for x, y in ideal))
    q = np.array([[float(t) for t in line.split()] for line in out.splitlines()])
    got = np.c_[m1[uv[:, 1], uv[:, 0]], m2[uv[:, 1], uv[:, 0]]]
    err = np.abs(q - got).max()
    assert err < 0.01, (path, err)
    worst = max(worst, err)
m1, m2, Kn = load('maps.yaml')
src = cv2.imread('in/left01.png', cv2.IMREAD_UNCHANGED)
out = cv2.imread('out/left01.png', cv2.IMREAD_UNCHANGED)
assert out.shape == src.shape == (480, 640), out.shape
ref = cv2.remap(src, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
assert (ref == out).all(), np.abs(ref.astype(int) - out).max()
jpg = cv2.imread('out/left02.jpg', cv2.IMREAD_UNCHANGED)
assert jpg is not None and jpg.shape == cv2.imread('in/left02.jpg', cv2.IMREAD_UNCHANGED).shape, jpg.shape
# alpha 0 (the default) keeps only source pixels; alpha 1 sees more: a smaller focal length
assert m1.min() > -0.01 and m1.max() < 639.01 and m2.min() > -0.01 and m2.max() < 479.01
assert wide_fx < Kn[0, 0] - 10, (wide_fx, Kn[0, 0])
print('maps agree with decal map --distort to %.2g px' % worst)
PYEOF

refused() {  # refused NAME PATTERN ARGS...: exit 2, one line naming PATTERN, nothing written
  local name=$1 pattern=$2
  shift 2
  set +e
  "$DECAL" undistort "$@" > /dev/null 2> err.txt
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat err.txt))"
  grep -q -- "$pattern" err.txt || fail "$name: message lacks '$pattern': $(cat err.txt)"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$name: not one line: $(cat err.txt)"
  [ ! -e bad ] && [ ! -e bad.yaml ] || fail "$name: an output was written"
}
{ printf 'P5\n64 48\n255\n'; head -c 3072 /dev/zero; } > small.pgm
refused "wrong size" "small.pgm: image is 64x48" --calib left.yaml --out-dir bad small.pgm
refused "alpha and fov" "not both" --calib left.yaml --maps bad.yaml --alpha 0.5 --fov-deg 90
refused "alpha range" "--alpha" --calib left.yaml --maps bad.yaml --alpha 2
refused "fov range" "--fov-deg" --calib left.yaml --maps bad.yaml --fov-deg 180
refused "maps format" "must end in" --calib left.yaml --maps bad.txt
refused "nothing to do" "give IMAGE" --calib left.yaml
refused "no out-dir" "--out-dir" --calib left.yaml in/left02.jpg
# An OpenCV calibration whose radial map folds 140 px from the centre: no alpha camera, a field of view works.
cat > wide.yml <<'YEOF'
%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 200., 0., 319.5, 0., 200., 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.3, 0., 0., 0., 0. ]
YEOF
refused "no alpha camera" "give --fov-deg F" --calib wide.yml --out-dir bad in/left02.jpg
"$DECAL" undistort --calib wide.yml --out-dir fov --fov-deg 60 --quiet in/left02.jpg || fail "--fov-deg on the folding lens"
[ -s fov/left02.jpg ] || fail "no fov/left02.jpg"
before=$(md5sum in/left02.jpg)
refused "own directory" "refusing to overwrite the input IMAGE" --calib left.yaml --out-dir in in/left02.jpg
[ "$(md5sum in/left02.jpg)" = "$before" ] || fail "an input was overwritten"
ls | grep -q '\.tmp\.' && fail "temporary file left behind"
echo "undistort.sh: ok"

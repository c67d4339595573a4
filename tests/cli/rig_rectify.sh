#!/usr/bin/env bash
# decal undistort --rig --rectify end to end on rigs with known cameras: the left camera of
# OpenCV's sample (calibrated here, opencv8) and a second camera at the OpenCV stereo sample's
# published pose (mrcal's rt_cam_ref: 0.4645 deg, T = (-83.175, 0.917, -0.042) mm), and a
# kannala-brandt fisheye pair; corners of both projected exactly by cv2 (projectPoints,
# fisheye.projectPoints). Checked: the vertical disparity of the corners after rectification
# is 0 (< 1e-4 px) for the pin-hole and the latitude-longitude rectification; P1, P2 are
# cv2.stereoRectify's (cv2.fisheye.stereoRectify's) on the same K, D, R, T; the maps load with
# cv2.FileStorage and cv2.remap with them gives the rectified images written; auto picks
# pin-hole for the narrow lens; bad input exits 2 with one line and writes nothing.
# Usage: bash rig_rectify.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
SRC=$2
source "$SRC/tests/support/cli_checks.sh"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
"$DECAL" calibrate --corners "$SRC/samples/opencv-left/corners.vnl" --board 9x6 --spacing 25mm --image-size 640x480 \
  --method zhang --model opencv8 -o left.yaml --quiet

# RIG.yaml (the rig YAML's keys: cam0, cam1 with camera_matrix, distortion_*, R, T), the corners, two images
/usr/bin/python3 - "$SRC/samples/opencv-left/original/left01.jpg" <<'PY' || fail "making the test rigs"
import sys, cv2, numpy as np
cal = cv2.FileStorage("left.yaml", cv2.FILE_STORAGE_READ)
K0 = cal.getNode("camera_matrix").mat()
K0[0, 1] = 0  # cv2.projectPoints has no skew
D0 = cal.getNode("distortion_coefficients").mat().reshape(-1)
K1 = K0.copy(); K1[0, 2] -= 15; K1[1, 2] += 14; K1[0, 0] *= 1.006; K1[1, 1] *= 1.006
D1 = D0 * 0.97
r = np.array([0.006064, 0.004043, -0.003549]); t = np.array([-83.175, 0.917, -0.042])
R = cv2.Rodrigues(r)[0]
obj = np.array([[c * 25.0, r_ * 25.0, 0] for r_ in range(6) for c in range(9)])
poses = [((0.2, -0.3, 0.05), (-60, -40, 450)), ((-0.3, 0.2, 0.1), (-110, -70, 600)), ((0.1, 0.45, -0.2), (-20, -90, 520)),
         ((0.4, 0.1, 0.3), (-150, 10, 700)), ((-0.1, -0.2, -0.3), (-90, -60, 380))]

def write_rig(name, cams, unit="mm"):
    fs = cv2.FileStorage(name, cv2.FILE_STORAGE_WRITE)
    fs.write("rig_cameras", 2); fs.write("reference", 0); fs.write("length_unit", unit)
    fs.write("board_width", 9); fs.write("board_height", 6)
    for i, (nm, K, model, params, coeffs, Ri, Ti) in enumerate(cams):
        fs.startWriteStruct("cam%d" % i, cv2.FileNode_MAP)
        fs.write("name", nm); fs.write("image_width", 640); fs.write("image_height", 480)
        fs.write("camera_matrix", K); fs.write("distortion_coefficients", np.array(coeffs, float).reshape(1, -1))
        fs.write("distortion_model", model)
        fs.write("distortion_params", np.array(params, float).reshape(1, -1))
        fs.write("distortion_domain", "normalized")
        fs.write("R", Ri); fs.write("T", np.array(Ti, float).reshape(3, 1))
        fs.endWriteStruct()
    fs.release()

def write_corners(name, project):
    with open(name, "w") as f:
        f.write("# filename x y level\n")
        for cam, prefix in ((0, "left"), (1, "right")):
            for n, (rv, tv) in enumerate(poses):
                Rb = cv2.Rodrigues(np.array(rv))[0]
                X = obj @ Rb.T + np.array(tv)
                if cam == 1: X = X @ R.T + t
                for q in project(cam, X):
                    f.write("%s%02d.png %r %r 0\n" % (prefix, n + 1, q[0], q[1]))

write_rig("rig.yaml", [("left*.png", K0, "opencv8", D0, D0, np.eye(3), [0, 0, 0]),
                       ("right*.png", K1, "opencv8", D1, D1, R, t)])
write_corners("corners.vnl", lambda cam, X: cv2.projectPoints(X, np.zeros(3), np.zeros(3), [K0, K1][cam], [D0, D1][cam])[0].reshape(-1, 2))
# the same pair in metres: the rectification does not depend on the unit
write_rig("rig_m.yaml", [("left*.png", K0, "opencv8", D0, D0, np.eye(3), [0, 0, 0]),
                         ("right*.png", K1, "opencv8", D1, D1, R, t / 1000)], "m")
# fisheye pair: kannala-brandt (cv::fisheye's law)
KF0 = np.array([[300.0, 0, 318.5], [0, 300.6, 242.25], [0, 0, 1]]); KF1 = KF0 * [[1.01], [1.01], [1]]
DF0 = np.array([0.02, -0.01, 0.003, -0.0005]); DF1 = np.array([0.015, -0.008, 0.002, -0.0004])
write_rig("fisheye.yaml", [("left*.png", KF0, "kannala-brandt", DF0, np.zeros(8), np.eye(3), [0, 0, 0]),
                           ("right*.png", KF1, "kannala-brandt", DF1, np.zeros(8), R, t)])
write_corners("fisheye.vnl", lambda cam, X: cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3),
              [KF0, KF1][cam], [DF0, DF1][cam])[0].reshape(-1, 2))
img = cv2.imread(sys.argv[1], cv2.IMREAD_GRAYSCALE)
cv2.imwrite("left01.png", img); cv2.imwrite("right01.png", cv2.flip(img, 1))
PY

disparity() {  # stdout of decal undistort -> the vertical disparity's RMS
  sed -n 's/^vertical disparity: RMS \([0-9.e+-]*\) px.*/\1/p' "$1"
}

"$DECAL" undistort --rig rig.yaml --rectify --corners corners.vnl --maps maps.yaml --out-dir out left01.png right01.png \
  > auto.txt || fail "rectify exit $?"
grep -q '^rectification pinhole of cam0 .left\*\.png. and cam1 .right\*\.png.: 640x480, baseline 83.18' auto.txt ||
  fail "summary: $(cat auto.txt)"
grep -q " corners in 5 frames" auto.txt || fail "corners: $(cat auto.txt)"
below "pin-hole vertical disparity" "$(disparity auto.txt)" 1e-4
"$DECAL" undistort --rig rig_m.yaml --rectify --corners corners.vnl --quiet --maps maps_m.yaml || fail "metres rig"
"$DECAL" undistort --rig rig.yaml --rectify --rectification latlon --corners corners.vnl --maps latlon.yaml > latlon.txt ||
  fail "latlon exit $?"
grep -q '^rectification latlon ' latlon.txt || fail "latlon summary: $(cat latlon.txt)"
below "latlon vertical disparity" "$(disparity latlon.txt)" 1e-4
"$DECAL" undistort --rig fisheye.yaml --rectify --rectification pinhole --corners fisheye.vnl --maps fpin.yaml > fpin.txt ||
  fail "fisheye pinhole exit $?"
grep -q '(cv::fisheye)' fpin.txt || fail "fisheye pair not through cv::fisheye: $(cat fpin.txt)"
below "fisheye pin-hole vertical disparity" "$(disparity fpin.txt)" 1e-4
"$DECAL" undistort --rig fisheye.yaml --rectify --rectification latlon --corners fisheye.vnl > flat.txt || fail "fisheye latlon"
below "fisheye latlon vertical disparity" "$(disparity flat.txt)" 1e-4

/usr/bin/python3 - <<'PY' || fail "maps and P against OpenCV"
import cv2, numpy as np
def node(fs, k):
    m = fs.getNode(k).mat(); assert m is not None, k; return m
rig = cv2.FileStorage("rig.yaml", cv2.FILE_STORAGE_READ)
c0, c1 = rig.getNode("cam0"), rig.getNode("cam1")
K0, K1 = c0.getNode("camera_matrix").mat(), c1.getNode("camera_matrix").mat()
D0, D1 = c0.getNode("distortion_coefficients").mat(), c1.getNode("distortion_coefficients").mat()
R, T = c1.getNode("R").mat(), c1.getNode("T").mat()
R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(K0, D0, K1, D1, (640, 480), R, T, flags=cv2.CALIB_ZERO_DISPARITY, alpha=0)
m = cv2.FileStorage("maps.yaml", cv2.FILE_STORAGE_READ)
assert m.getNode("rectification").string() == "pinhole"
for k, want in (("cam0_R", R1), ("cam1_R", R2), ("cam0_P", P1), ("cam1_P", P2), ("Q", Q)):
    assert np.allclose(node(m, k), want, rtol=1e-9, atol=1e-9), (k, node(m, k), want)
assert P2[0, 3] < 0
mm = cv2.FileStorage("maps_m.yaml", cv2.FILE_STORAGE_READ)
assert np.allclose(node(mm, "cam1_P")[:, 3] * 1000, P2[:, 3], rtol=1e-9), "metres rig"
assert np.allclose(node(mm, "cam0_map1"), node(m, "cam0_map1"), atol=1e-4), "metres rig maps"
for cam, name in ((0, "left01.png"), (1, "right01.png")):
    m1, m2 = node(m, "cam%d_map1" % cam), node(m, "cam%d_map2" % cam)
    assert m1.dtype == np.float32 and m1.shape == (480, 640) == m2.shape
    want = cv2.initUndistortRectifyMap([K0, K1][cam], [D0, D1][cam], [R1, R2][cam], [P1, P2][cam], (640, 480), cv2.CV_32FC1)
    assert np.abs(m1 - want[0]).max() < 1e-3 and np.abs(m2 - want[1]).max() < 1e-3, "maps differ from OpenCV's"
    src = cv2.imread(name, cv2.IMREAD_UNCHANGED)
    out = cv2.imread("out/" + name, cv2.IMREAD_UNCHANGED)
    again = cv2.remap(src, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    assert out.shape == src.shape and np.abs(out.astype(int) - again.astype(int)).max() <= 1, "remap differs"
    assert out.mean() > 20, "rectified image is black"
f = cv2.FileStorage("fpin.yaml", cv2.FILE_STORAGE_READ)
fr = cv2.FileStorage("fisheye.yaml", cv2.FILE_STORAGE_READ)
g0, g1 = fr.getNode("cam0"), fr.getNode("cam1")
FR1, FR2, FP1, FP2, FQ = cv2.fisheye.stereoRectify(g0.getNode("camera_matrix").mat(), g0.getNode("distortion_params").mat(),
    g1.getNode("camera_matrix").mat(), g1.getNode("distortion_params").mat(), (640, 480), R, T,
    cv2.fisheye.CALIB_ZERO_DISPARITY, newImageSize=(640, 480), balance=0.0, fov_scale=1.0)
for k, want in (("cam0_R", FR1), ("cam1_R", FR2), ("cam0_P", FP1), ("cam1_P", FP2)):
    assert np.allclose(node(f, k), want, rtol=1e-9, atol=1e-9), (k, node(f, k), want)
l = cv2.FileStorage("latlon.yaml", cv2.FILE_STORAGE_READ)
assert l.getNode("rectification").string() == "latlon"
w, h, fl = int(l.getNode("image_width").real()), int(l.getNode("image_height").real()), l.getNode("latlon_f").real()
assert node(l, "cam0_map1").shape == (h, w) and 300 < fl < 700, (w, h, fl)
PY

# bad input: one line, exit 2, nothing written
expect_refusal() {  # WHAT ARGS...
  local what=$1; shift
  set +e; "$DECAL" undistort "$@" > refusal.out 2> refusal.err; local rc=$?; set -e
  [[ $rc == 2 ]] || fail "$what: exit $rc, expected 2 ($(cat refusal.err))"
  [[ $(wc -l < refusal.err) == 1 ]] || fail "$what: not one line: $(cat refusal.err)"
  grep -q '^decal: ' refusal.err || fail "$what: $(cat refusal.err)"
}
expect_refusal "missing rig" --rig nothere.yaml --rectify --maps x.yaml
expect_refusal "no --rectify" --rig rig.yaml --maps x.yaml
expect_refusal "odd images" --rig rig.yaml --rectify --out-dir o2 left01.png
expect_refusal "same pair" --rig rig.yaml --rectify --pair 1,1 --maps x.yaml
expect_refusal "camera 2" --rig rig.yaml --rectify --pair 0,2 --maps x.yaml
expect_refusal "onto the input" --rig rig.yaml --rectify --out-dir . left01.png right01.png
expect_refusal "no frame in common" --rig rig.yaml --rectify --corners <(grep -v '^right' corners.vnl) --maps x.yaml
sed 's/^\( *\)R: !!opencv-matrix/\1Rx: !!opencv-matrix/' rig.yaml > broken.yaml
expect_refusal "no R" --rig broken.yaml --rectify --maps x.yaml
grep -q 'key cam0.R: missing' refusal.err || fail "no R: $(cat refusal.err)"
[[ ! -e x.yaml && ! -e o2 ]] || fail "a refused run wrote a file"
echo ok

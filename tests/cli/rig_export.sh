#!/usr/bin/env bash
# decal calibrate with two cameras on OpenCV's sample stereo pairs (samples/opencv-stereo), its
# exports loaded by their consumers' own tools: --cameramodel-dir by mrcal (extrinsics =
# the rig YAML's R, T; mrcal-stereo rectifies the pair with them, its baseline the rig's;
# mrcal-graft-models takes camera 1's extrinsics),
# --ros-camera-info-dir by PyYAML (R, P = cv2.fisheye.stereoRectify's on the same K, D, R, T
# in metres; the right camera's P[0][3] = -fx' B), --kalibr by PyYAML (exact kannala-brandt
# -> pinhole-equidistant with the camera's own numbers, T_cn_cnm1 = [R | T/1000]); the default
# model (division, none of Kalibr's) -> the best fit with a warning naming its RMS and max;
# decal undistort --rig on the rig: rows aligned within the calibration's noise.
# Usage: bash rig_export.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
SRC=$2
S=$SRC/samples/opencv-stereo
source "$SRC/tests/support/cli_checks.sh"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
B=(--corners "$S/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' --board 9x6 --spacing 25mm --image-size 640x480)

"$DECAL" calibrate "${B[@]}" --method zhang --model kannala-brandt -o kb/rig.yaml --cameramodel-dir kb/cm \
  --ros-camera-info-dir kb/ros --kalibr kb/camchain.yaml > kb.out 2> kb.err || fail "kannala-brandt rig exit $?"
[[ ! -s kb.err ]] || fail "exact exports warned: $(cat kb.err)"
for f in kb/cm/camera-0.cameramodel kb/cm/camera-1.cameramodel kb/ros/camera-0.yaml kb/ros/camera-1.yaml kb/camchain.yaml; do
  [[ -s $f ]] || fail "no $f"
done

mkdir st
mrcal-stereo --az-fov-deg 60 --el-fov-deg 45 --outdir st kb/cm/camera-0.cameramodel kb/cm/camera-1.cameramodel \
  "$SRC/samples/opencv-left/original/left01.jpg" "$S/right/right01.jpg" > st.out 2>&1 || fail "mrcal-stereo: $(tail -3 st.out)"
[[ -s st/left01-rectified.png && -s st/right01-rectified.png ]] || fail "mrcal-stereo wrote no rectified images"
mrcal-graft-models kb/cm/camera-0.cameramodel kb/cm/camera-1.cameramodel > grafted.cameramodel 2> graft.err ||
  fail "mrcal-graft-models: $(cat graft.err)"

/usr/bin/python3 - <<'PY' || fail "exports against their consumers' readers"
import cv2, mrcal, numpy as np, yaml
rig = cv2.FileStorage("kb/rig.yaml", cv2.FILE_STORAGE_READ)
cams = [rig.getNode("cam%d" % i) for i in (0, 1)]
R, T = cams[1].getNode("R").mat(), cams[1].getNode("T").mat().reshape(3)
own = [cv2.FileStorage("kb/rig-cam%d.yaml" % i, cv2.FILE_STORAGE_READ) for i in (0, 1)]
K = [o.getNode("camera_matrix").mat() for o in own]
D = [o.getNode("distortion_params").mat().reshape(-1) for o in own]
# mrcal
for i in (0, 1):
    m = mrcal.cameramodel("kb/cm/camera-%d.cameramodel" % i)
    want = np.zeros(6) if i == 0 else np.r_[cv2.Rodrigues(R)[0].ravel(), T]
    assert np.allclose(m.extrinsics_rt_fromref(), want, rtol=0, atol=1e-12), (i, m.extrinsics_rt_fromref(), want)
g = mrcal.cameramodel("grafted.cameramodel")
assert np.allclose(g.extrinsics_rt_fromref(), np.r_[cv2.Rodrigues(R)[0].ravel(), T], rtol=0, atol=1e-7), "grafted extrinsics (10 digits)"
assert np.allclose(g.intrinsics()[1], mrcal.cameramodel("kb/cm/camera-0.cameramodel").intrinsics()[1]), "grafted intrinsics"
r0, r1 = (mrcal.cameramodel("st/rectified%d.cameramodel" % i) for i in (0, 1))
rt10 = mrcal.compose_rt(r1.extrinsics_rt_fromref(), mrcal.invert_rt(r0.extrinsics_rt_fromref()))
assert abs(np.linalg.norm(rt10[3:]) - np.linalg.norm(T)) < 1e-9 * np.linalg.norm(T), (rt10, np.linalg.norm(T))
# ROS
ros = [yaml.safe_load(open("kb/ros/camera-%d.yaml" % i)) for i in (0, 1)]
assert [r["camera_name"] for r in ros] == ["left", "right"], [r["camera_name"] for r in ros]
for i in (0, 1):
    assert ros[i]["distortion_model"] == "equidistant"
    assert np.allclose(np.array(ros[i]["camera_matrix"]["data"]).reshape(3, 3), K[i], rtol=1e-15)
    assert np.allclose(ros[i]["distortion_coefficients"]["data"], D[i], rtol=1e-15)
R1, R2, P1, P2, Q = cv2.fisheye.stereoRectify(K[0], D[0], K[1], D[1], (640, 480), R, T / 1000,
                                              cv2.fisheye.CALIB_ZERO_DISPARITY, newImageSize=(640, 480), balance=0.0, fov_scale=1.0)
for i, Rw, Pw in ((0, R1, P1), (1, R2, P2)):
    assert np.allclose(np.array(ros[i]["rectification_matrix"]["data"]).reshape(3, 3), Rw, rtol=1e-9, atol=1e-12), i
    assert np.allclose(np.array(ros[i]["projection_matrix"]["data"]).reshape(3, 4), Pw, rtol=1e-9, atol=1e-9), i
P2 = np.array(ros[1]["projection_matrix"]["data"]).reshape(3, 4)
assert abs(P2[0, 3] + P2[0, 0] * np.linalg.norm(T) / 1000) < 1e-9 * P2[0, 0], P2
# Kalibr
kal = yaml.safe_load(open("kb/camchain.yaml"))
assert sorted(kal) == ["cam0", "cam1"]
for i in (0, 1):
    c = kal["cam%d" % i]
    assert (c["camera_model"], c["distortion_model"], c["resolution"]) == ("pinhole", "equidistant", [640, 480]), c
    assert np.allclose(c["intrinsics"], [K[i][0, 0], K[i][1, 1], K[i][0, 2], K[i][1, 2]], rtol=1e-15)
    assert np.allclose(c["distortion_coeffs"], D[i], rtol=1e-15)
Tc = np.array(kal["cam1"]["T_cn_cnm1"])
assert np.allclose(Tc[:3, :3], R, atol=1e-15) and np.allclose(Tc[:3, 3], T / 1000, rtol=1e-15) and np.allclose(Tc[3], [0, 0, 0, 1])
PY

# the default model: division, none of Kalibr's
"$DECAL" calibrate "${B[@]}" -o auto.yaml --kalibr auto_camchain.yaml > auto.out 2> auto.err || fail "default rig exit $?"
[[ $(grep -c "^decal: warning: Kalibr camchain: camera '.*': decal's division model (pixel coordinates) is none of Kalibr's: written as the best fit pinhole-[a-z]*, RMS [0-9.e-]* px, max [0-9.e-]* px" auto.err) == 2 ]] ||
  fail "no fit warning per camera: $(cat auto.err)"
[[ $(grep -c "# not exact: camera" auto_camchain.yaml) == 2 ]] || fail "the camchain does not say it is a fit"
for max in $(sed -n 's/.* max \([0-9.e-]*\) px over.*/\1/p' auto.err); do below "Kalibr fit max" "$max" 0.5; done

# rectified with the rig's cameras (native kannala-brandt from rig-camN.yaml): vertical disparity of the corners
"$DECAL" undistort --rig kb/rig.yaml --rectify --corners "$S/corners.vnl" > rect.out 2> rect.err || fail "rectify exit $?"
[[ ! -s rect.err ]] || fail "rectify warned: $(cat rect.err)"
grep -q '^rectification pinhole .*(cv::fisheye)$' rect.out || fail "not cv::fisheye's pin-hole: $(cat rect.out)"
grep -q 'over 702 corners in 13 frames' rect.out || fail "corners: $(cat rect.out)"
below "rectified vertical disparity RMS" "$(sed -n 's/^vertical disparity: RMS \([0-9.]*\) px.*/\1/p' rect.out)" 0.35
echo ok

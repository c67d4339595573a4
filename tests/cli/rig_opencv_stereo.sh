#!/usr/bin/env bash
# calibrate with two cameras on OpenCV's sample stereo pairs (samples/opencv-stereo): the
# baseline against the published ~83.5 mm, the rig YAML read by OpenCV's cv::FileStorage with
# R, T, E, F, P1, P2, Q consistent with one another (P2[0,3] = -f * baseline), the per-camera
# YAMLs, the summary, and --fix-intrinsics with one camera's own calibration.
# Usage: bash rig_opencv_stereo.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
S=$2/samples/opencv-stereo
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$2/tests/support/cli_checks.sh"
B=(--board 9x6 --spacing 25mm --image-size 640x480)

"$DECAL" calibrate --corners "$S/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" \
  -o "$T/rig.yaml" > "$T/out.txt" || fail "rig calibrate exit $?"
grep -q '^.*rig.yaml: 2 cameras, 13 frames, reference cam0, RMS [0-9.]* px' "$T/out.txt" || fail "summary: $(cat "$T/out.txt")"
grep -q '^worst frames: ' "$T/out.txt" || fail "no worst frames line"
[[ -s "$T/rig-cam0.yaml" && -s "$T/rig-cam1.yaml" ]] || fail "no per-camera YAMLs"
# Published: OpenCV joint 83.453 mm, mrcal OPENCV8 83.180 mm, OpenCV fixed intrinsics 83.623 mm.
near "baseline" "$(scalar baseline <(sed -n '/^cam1:/,$p' "$T/rig.yaml"))" 83.5 0.6

/usr/bin/python3 - "$T/rig.yaml" "$T/rig-cam1.yaml" <<'PY' || fail "OpenCV reading of the rig YAML"
import cv2, numpy as np, sys
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
m = {k: fs.getNode(k).mat() for k in ("R", "T", "E", "F", "R1", "R2", "P1", "P2", "Q", "M1", "M2", "D1", "D2")}
for k, v in m.items():
    assert v is not None, k + " unreadable"
R, T = m["R"], m["T"].reshape(3)
assert np.allclose(R @ R.T, np.eye(3), atol=1e-12), "R not a rotation"
b = np.linalg.norm(T)
assert 82.9 < b < 84.1, "baseline %f" % b
assert T[0] < -80, "the right camera is not to the right: T %s" % T
tx = np.array([[0, -T[2], T[1]], [T[2], 0, -T[0]], [-T[1], T[0], 0]])
assert np.allclose(m["E"], tx @ R, atol=1e-9), "E != [T]x R"
F = np.linalg.inv(m["M2"]).T @ m["E"] @ np.linalg.inv(m["M1"])
assert np.allclose(m["F"], F, rtol=1e-9, atol=1e-15), "F != K2^-T E K1^-1"
P1, P2 = m["P1"], m["P2"]
f = P1[0, 0]
assert abs(P2[0, 3] - (-f * b)) < 1e-6 * f * b, "P2[0,3] %f != -f*baseline %f" % (P2[0, 3], -f * b)
assert abs(1.0 / m["Q"][3, 2] - (-b)) < 1e-6 * b or abs(1.0 / m["Q"][3, 2] - b) < 1e-6 * b, "Q[3,2] %f" % m["Q"][3, 2]
# The rectified rotations make the epipolar lines horizontal: the baseline along x in both.
t_rect = m["R2"] @ T
assert abs(t_rect[1]) < 1e-9 * b and abs(t_rect[2]) < 1e-9 * b, "rectified baseline %s" % t_rect
cam = fs.getNode("cam1")
assert cam.getNode("name").string() == "right*.jpg", cam.getNode("name").string()
assert np.allclose(cam.getNode("T").mat().reshape(3), T)
assert cam.getNode("extrinsics_sigma").mat() is not None, "no extrinsics_sigma"
single = cv2.FileStorage(sys.argv[2], cv2.FILE_STORAGE_READ)
assert np.allclose(single.getNode("camera_matrix").mat(), cam.getNode("camera_matrix").mat())
assert single.getNode("nframes").real() == 13
PY

# --fix-intrinsics: the left camera's own single-camera calibration, held.
"$DECAL" calibrate --corners "$2/samples/opencv-left/corners.vnl" "${B[@]}" -o "$T/left.yaml" --quiet
"$DECAL" calibrate --corners "$S/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" \
  --fix-intrinsics 0="$T/left.yaml" -o "$T/fixed.yaml" > "$T/fixed.txt" || fail "--fix-intrinsics exit $?"
grep -q '^cam0 left\*.jpg: .*(fixed)$' "$T/fixed.txt" || fail "fixed camera not marked: $(cat "$T/fixed.txt")"
[[ "$(matrix camera_matrix "$T/left.yaml" | head -1)" == "$(matrix camera_matrix "$T/fixed-cam0.yaml" | head -1)" ]] ||
  fail "the fixed camera's fx moved"
near "baseline (fixed left)" "$(scalar baseline <(sed -n '/^cam1:/,$p' "$T/fixed.yaml"))" 83.5 0.8
# Held-out frames: train on the pairs at even positions, score the odd ones (mrcal OPENCV8:
# 0.222 px on this split; OpenCV rational joint 0.825 px).
awk '/^#/ || $1 ~ /(01|03|05|07|09|12|14)\.jpg/' "$S/corners.vnl" > "$T/even.vnl"
awk '/^#/ || $1 ~ /(02|04|06|08|11|13)\.jpg/' "$S/corners.vnl" > "$T/odd.vnl"
"$DECAL" calibrate --corners "$T/even.vnl" --test-corners "$T/odd.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" \
  -o "$T/even.yaml" > "$T/even.txt" || fail "--test-corners exit $?"
grep -q '^held-out epipolar RMS [0-9.]* px, worst test frame [0-9]* ([0-9.]* px)$' "$T/even.txt" || fail "held-out line: $(cat "$T/even.txt")"
below "held-out epipolar RMS (even -> odd)" "$(scalar test_epipolar_rms_px "$T/even.yaml")" 0.24
# --cross-validate: both halves and the halves' difference in the YAML.
"$DECAL" calibrate --corners "$S/corners.vnl" --camera 'left*.jpg' --camera 'right*.jpg' "${B[@]}" --cross-validate \
  -o "$T/cv.yaml" > "$T/cv.txt" || fail "--cross-validate exit $?"
grep -q '^cross-validation: epipolar RMS even->odd [0-9.]* px, odd->even [0-9.]* px; halves differ by [0-9.]* deg, [0-9.]* mm$' \
  "$T/cv.txt" || fail "cross-validation line: $(cat "$T/cv.txt")"
below "cross-validation even->odd" "$(scalar even_on_odd_epipolar_px "$T/cv.yaml")" 0.24
below "cross-validation odd->even" "$(scalar odd_on_even_epipolar_px "$T/cv.yaml")" 0.30
below "halves' translation difference" "$(scalar translation "$T/cv.yaml")" 1.2

# Image folders, one per camera: decal detects the corners itself (the same pairs by name).
"$DECAL" calibrate --camera "$2/samples/opencv-left/original" --camera "$S/right" --board 9x6 --spacing 25mm \
  -o "$T/img.yaml" > "$T/img.txt" || fail "--camera DIR exit $?"
grep -q 'img.yaml: 2 cameras, 13 frames' "$T/img.txt" || fail "folders: $(cat "$T/img.txt")"
near "baseline (folders)" "$(scalar baseline <(sed -n '/^cam1:/,$p' "$T/img.yaml"))" 83.5 0.6
echo ok

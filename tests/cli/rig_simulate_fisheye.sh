#!/usr/bin/env bash
# decal simulate --rig-spec with a fisheye pair past 90 deg (a kannala-brandt lens and a
# double-sphere lens, 110 deg field stops, toed out by 30 deg): the views hold corners more
# than 90 deg off the axis, and decal calibrate --camera ... recovers the true extrinsics.
# Usage: bash rig_simulate_fisheye.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$2/tests/support/cli_checks.sh"
# Tolerances: 5 times the joint solve's 1-sigma on this rig (extrinsics_sigma ~0.01 deg, ~0.06 mm at 0.3 px noise).
ROT_TOL_DEG=0.05
TRANS_TOL_MM=0.3
MIN_INCIDENCE_DEG=100  # the widest corner seen by each camera is past this

cat > "$T/fisheye.rig" <<'SPEC'
camera lens=kannala-brandt fx=300 image-size=1280x1024 kb=0.03,-0.01,0.002,0 max-incidence-deg=110
camera lens=double-sphere fx=250 image-size=1280x1024 ds=-0.2,0.6 principal-point=650,505 max-incidence-deg=110 rvec-deg=0,-30,0 tvec=-129.9,0,-75
SPEC
"$DECAL" simulate --rig-spec "$T/fisheye.rig" --board 10x7 --spacing 40mm --images 24 --noise 0.3 --seed 5 \
  --out "$T/sim" || fail "simulate exit $?"
"$DECAL" calibrate --corners "$T/sim/corners.vnl" --camera 'cam0-*' --camera 'cam1-*' --board 10x7 --spacing 40mm \
  --image-size 1280x1024 -o "$T/rig.yaml" --quiet || fail "calibrate exit $?"
/usr/bin/python3 - "$T/sim" "$T/rig.yaml" "$ROT_TOL_DEG" "$TRANS_TOL_MM" "$MIN_INCIDENCE_DEG" <<'PY' || fail "fisheye rig against the truth"
import cv2, numpy as np, sys
tfs = cv2.FileStorage(sys.argv[1] + "/rig-truth.yaml", cv2.FILE_STORAGE_READ)
rig = cv2.FileStorage(sys.argv[2], cv2.FILE_STORAGE_READ)
rot_tol, trans_tol, min_inc = map(float, sys.argv[3:6])
W, H, S = (tfs.getNode(k).real() for k in ("board_width", "board_height", "square_size"))
P = np.array([[c * S, r * S, 0] for r in range(int(H)) for c in range(int(W))])
cams, frames = tfs.getNode("cameras"), tfs.getNode("frames")
E = []
for c in range(cams.size()):
    R, _ = cv2.Rodrigues(cams.at(c).getNode("rvec").mat().reshape(3))
    E.append((R, cams.at(c).getNode("tvec").mat().reshape(3)))
widest = [0.0, 0.0]
for i in range(frames.size()):
    f = frames.at(i)
    Rb, _ = cv2.Rodrigues(f.getNode("rvec").mat().reshape(3))
    for j in range(f.getNode("cameras").size()):
        c = int(f.getNode("cameras").at(j).real())
        R, t = E[c]
        X = R @ (Rb @ P.T + f.getNode("tvec").mat().reshape(3, 1)) + t.reshape(3, 1)
        # corners the lens images: within its 110 deg stop (those beyond are missing in the .vnl)
        inc = np.degrees(np.arctan2(np.hypot(X[0], X[1]), X[2]))
        widest[c] = max(widest[c], inc[inc <= 110].max())
print("widest corner: cam0 %.1f deg, cam1 %.1f deg" % tuple(widest))
assert min(widest) > min_inc, "no corner past %g deg in some camera" % min_inc
R1, _ = cv2.Rodrigues(cams.at(1).getNode("rvec").mat().reshape(3))
n = rig.getNode("cam1")
d, _ = cv2.Rodrigues(n.getNode("R").mat() @ R1.T)
rot = np.degrees(np.linalg.norm(d))
tr = np.linalg.norm(n.getNode("T").mat().reshape(3) - cams.at(1).getNode("tvec").mat().reshape(3))
print("cam1: rotation error %.4f deg, translation error %.3f mm" % (rot, tr))
assert rot < rot_tol and tr < trans_tol, "off the truth by %.4f deg, %.3f mm" % (rot, tr)
PY
echo "rig_simulate_fisheye: ok"

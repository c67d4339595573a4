#!/usr/bin/env bash
# decal simulate --rig-spec: a 3-camera rig whose camera 2 shares frames only with camera 1
# (joined to the reference through it), frames seen by one camera alone, a quarter of the
# frames cut by the image edges; decal calibrate --camera ... on its corners recovers the true
# extrinsics. Also: the files pair by mrcal's frame-number rule, the same flags give the same
# bytes, a bad spec line is refused with FILE:LINE and exit 2.
# Usage: bash rig_simulate.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$2/tests/support/cli_checks.sh"
# Tolerances: the joint solve's 1-sigma on this rig is ~0.05 deg and ~0.4 mm per camera
# (extrinsics_sigma, 0.3 px noise); 5 sigma.
ROT_TOL_DEG=0.25
TRANS_TOL_MM=2.0

cat > "$T/chain.rig" <<'SPEC'
# three cameras on an arc looking out 30 deg apart
camera lens=stereographic fx=800 image-size=1280x800
camera lens=equidistant fx=700 image-size=1280x800 principal-point=635,402 rvec-deg=0,-30,0 tvec=-76.6,0,-67.3
camera lens=equisolid fx=760 image-size=1280x800 rvec-deg=0.5,-60,0 tvec=-20.7,2,-195.9
link 0,1
link 1,2
link 0
link 2
SPEC
SIM=(--rig-spec "$T/chain.rig" --board 10x7 --spacing 40mm --images 36 --noise 0.3 --partial 0.25)
"$DECAL" simulate "${SIM[@]}" --out "$T/sim" || fail "simulate exit $?"
"$DECAL" simulate "${SIM[@]}" --out "$T/again" || fail "simulate exit $?"
cmp -s "$T/sim/corners.vnl" "$T/again/corners.vnl" && cmp -s "$T/sim/rig-truth.yaml" "$T/again/rig-truth.yaml" ||
  fail "the same flags gave different files"
grep -q '^cam0-0001.png ' "$T/sim/corners.vnl" && grep -q '^cam1-0001.png ' "$T/sim/corners.vnl" ||
  fail "frame 1 is not named cam0-0001.png / cam1-0001.png"
grep -q -- ' - - -$' "$T/sim/corners.vnl" || fail "no partial view (missing corners)"
# camera 2 and the reference never share a frame
both=$(awk '!/^#/ { split($1, a, /[-.]/); seen[a[2]] = seen[a[2]] " " a[1] }
            END { for (f in seen) if (seen[f] ~ /cam0/ && seen[f] ~ /cam2/) n++; print n + 0 }' "$T/sim/corners.vnl")
[[ $both == 0 ]] || fail "$both frames seen by cam0 and cam2"

"$DECAL" calibrate --corners "$T/sim/corners.vnl" --camera 'cam0-*' --camera 'cam1-*' --camera 'cam2-*' \
  --board 10x7 --spacing 40mm --image-size 1280x800 -o "$T/rig.yaml" --quiet || fail "calibrate exit $?"
/usr/bin/python3 - "$T/sim/rig-truth.yaml" "$T/rig.yaml" "$ROT_TOL_DEG" "$TRANS_TOL_MM" <<'PY' || fail "extrinsics against the truth"
import cv2, numpy as np, sys
tfs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
truth = tfs.getNode("cameras")
rig = cv2.FileStorage(sys.argv[2], cv2.FILE_STORAGE_READ)
rot_tol, trans_tol = float(sys.argv[3]), float(sys.argv[4])
for c in (1, 2):
    t = truth.at(c)
    Rt, _ = cv2.Rodrigues(t.getNode("rvec").mat().reshape(3))
    n = rig.getNode("cam%d" % c)
    d, _ = cv2.Rodrigues(n.getNode("R").mat() @ Rt.T)
    rot = np.degrees(np.linalg.norm(d))
    tr = np.linalg.norm(n.getNode("T").mat().reshape(3) - t.getNode("tvec").mat().reshape(3))
    print("cam%d: rotation error %.4f deg, translation error %.3f mm" % (c, rot, tr))
    assert rot < rot_tol and tr < trans_tol, "cam%d off the truth by %.4f deg, %.3f mm" % (c, rot, tr)
PY

# A bad spec line: FILE:LINE, exit 2, nothing written.
printf 'camera lens=stereographic fx=800 image-size=1280x800\ncamera lens=stereographic fx=800 image-size=1280x800 tvec=1,2\n' > "$T/bad.rig"
set +e
"$DECAL" simulate --rig-spec "$T/bad.rig" --board 10x7 --spacing 40mm --out "$T/bad" 2> "$T/err"
rc=$?
set -e
[[ $rc == 2 ]] || fail "bad spec: exit $rc"
grep -q "bad.rig:2: tvec='1,2'" "$T/err" || fail "bad spec message: $(cat "$T/err")"
[[ ! -e "$T/bad" ]] || fail "bad spec: an output directory was made"
echo "rig_simulate: ok"

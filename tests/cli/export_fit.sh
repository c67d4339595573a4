#!/usr/bin/env bash
# The exports' fit errors on OpenCV's fisheye test corners (samples/fisheye-jy): the default's
# stdout states each fitted export's RMS and max, its stderr warns about the ROS camera_info,
# which cv2 reads back (the way ROS's image_geometry does) no worse than the YAML's
# ros_fit_max_px says; --for ros chooses a model ROS loads exactly and says what that gave up;
# bad --for values exit 2 with one line; --max-export-error exits 1 after writing.
# Usage: bash export_fit.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: export_fit.sh DECAL_BINARY SOURCE_DIR}
SRC=${2:?usage: export_fit.sh DECAL_BINARY SOURCE_DIR}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

JY=(--corners "$SRC/samples/fisheye-jy/corners.vnl" --board 8x6 --spacing 24.4mm --image-size 1280x800)
"$DECAL" calibrate "${JY[@]}" -o "$T/jy.yaml" --ros-camera-info "$T/jy.ros.yaml" > "$T/jy.txt" 2> "$T/jy.err" ||
  fail "default calibrate: exit $? $(cat "$T/jy.err")"
grep -Eq '^export camera_matrix/distortion_coefficients \(fit OpenCV.s rational model\): RMS [0-9.]+ px, max [0-9.]+ px over the observed region$' "$T/jy.txt" ||
  fail "no OpenCV keys line: $(cat "$T/jy.txt")"
grep -Eq '^export ROS camera_info \(fit (equidistant|rational_polynomial), as image_geometry reads it\): RMS [0-9.]+ px, max [0-9.]+ px' "$T/jy.txt" ||
  fail "no ROS line: $(cat "$T/jy.txt")"
[ "$(grep -c '^decal: warning: ROS camera_info' "$T/jy.err")" = 1 ] || fail "ROS warning: $(cat "$T/jy.err")"
grep -q 'use --model kannala-brandt' "$T/jy.err" || fail "the warning names no alternative: $(cat "$T/jy.err")"
# image_geometry's reading of the file against decal's own model (decal map) at the corners
grep -v '^#' "$SRC/samples/fisheye-jy/corners.vnl" | awk '$2 != "-" {print $2, $3}' > "$T/px.txt"
"$DECAL" map --calib "$T/jy.yaml" --undistort < "$T/px.txt" > "$T/ideal.txt" || fail "decal map --undistort"
/usr/bin/python3 - "$T" <<'PY' || fail "ROS read-back"
import sys, cv2, numpy as np, yaml
t = sys.argv[1]
ros = yaml.safe_load(open(t + '/jy.ros.yaml'))
K = np.array(ros['camera_matrix']['data']).reshape(3, 3)
D = np.array(ros['distortion_coefficients']['data'])
fs = cv2.FileStorage(t + '/jy.yaml', cv2.FILE_STORAGE_READ)
Kn = fs.getNode('camera_matrix').mat()
ros_max = fs.getNode('ros_fit_max_px').real()
assert ros_max > 0, ros_max
q = np.loadtxt(t + '/px.txt')
ideal = np.loadtxt(t + '/ideal.txt')
x = (np.linalg.inv(Kn) @ np.c_[ideal, np.ones(len(ideal))].T).T  # the native model's rays
if ros['distortion_model'] == 'equidistant':
    p, _ = cv2.fisheye.projectPoints(x.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
else:
    p, _ = cv2.projectPoints(x, np.zeros(3), np.zeros(3), K, D)
err = np.linalg.norm(p.reshape(-1, 2) - q, axis=1).max()
print('%s: max forward error at the corners %.3f px, ros_fit_max_px %.3f' % (ros['distortion_model'], err, ros_max))
assert err <= 1.1 * ros_max + 0.01, (err, ros_max)
PY

# --for ros: a model ROS loads exactly, and what that gave up
"$DECAL" calibrate "${JY[@]}" -o "$T/ros.yaml" --ros-camera-info "$T/ros.ros.yaml" --for ros > "$T/ros.txt" 2> "$T/ros.err" ||
  fail "--for ros: exit $? $(cat "$T/ros.err")"
grep -Eq '^--for ros: chose zhang/(opencv8|kannala-brandt) [0-9.]+ px \(held-out RMS\), unrestricted [a-z]+/[a-z0-9-]+ [0-9.]+ px: gave up -?[0-9.]+ px$' "$T/ros.txt" ||
  fail "--for ros line: $(cat "$T/ros.txt")"
/usr/bin/python3 - "$T" <<'PY' || fail "--for ros YAML"
import sys, cv2, yaml
fs = cv2.FileStorage(sys.argv[1] + '/ros.yaml', cv2.FILE_STORAGE_READ)
m = fs.getNode('model_selection')
assert m.getNode('for').string() == 'ros'
assert m.getNode('chosen').string() in ('zhang/opencv8', 'zhang/kannala-brandt'), m.getNode('chosen').string()
given_up = m.getNode('held_out_given_up_px').real()
assert abs(given_up - (m.getNode('chosen_score').real() - m.getNode('unrestricted_score').real())) < 1e-12
assert given_up > -0.01 * m.getNode('unrestricted_score').real(), given_up
# ROS holds the choice exactly: its own coefficients, not a fit
ros = yaml.safe_load(open(sys.argv[1] + '/ros.ros.yaml'))
if m.getNode('chosen').string() == 'zhang/opencv8':
    assert ros['distortion_model'] == 'rational_polynomial'
    assert ros['distortion_coefficients']['data'] == list(fs.getNode('distortion_coefficients').mat().ravel())
else:
    assert ros['distortion_model'] == 'equidistant'
    assert ros['distortion_coefficients']['data'] == list(fs.getNode('distortion_params').mat().ravel())
PY

# bad values: one line, exit 2, nothing written
for bad in "matlab" "ros,," "opencv-fisheye,mrcal"; do
  "$DECAL" calibrate "${JY[@]}" -o "$T/bad.yaml" --for "$bad" > /dev/null 2> "$T/bad.err"
  rc=$?
  [ "$rc" = 2 ] || fail "--for $bad: exit $rc"
  [ "$(wc -l < "$T/bad.err")" = 1 ] && grep -q -- '--for' "$T/bad.err" || fail "--for $bad: $(cat "$T/bad.err")"
  [ -e "$T/bad.yaml" ] && fail "--for $bad wrote its output"
done
"$DECAL" calibrate "${JY[@]}" -o "$T/bad.yaml" --max-export-error 0 > /dev/null 2> "$T/bad.err"
[ $? = 2 ] || fail "--max-export-error 0 accepted"

# the gate: exit 1 once the outputs are written (the division model's OpenCV-8 fit errs by 1.7 px);
# --for opencv-fisheye judges the fisheye keys only, exact for the kannala-brandt it chooses
"$DECAL" calibrate "${JY[@]}" --method decoupled -o "$T/gate.yaml" --max-export-error 0.5 > "$T/gate.txt" 2> "$T/gate.err"
rc=$?
[ "$rc" = 1 ] || fail "--max-export-error 0.5 on division's OpenCV-8 fit: exit $rc $(cat "$T/gate.err")"
grep -q 'quality gate failed: export fit error .* > --max-export-error 0.5000 px (outputs written)' "$T/gate.err" || fail "$(cat "$T/gate.err")"
[ -s "$T/gate.yaml" ] || fail "the gate left no outputs"
"$DECAL" calibrate "${JY[@]}" -o "$T/gate.yaml" --for opencv-fisheye --max-export-error 0.5 > /dev/null 2> "$T/gate.err" ||
  fail "--for opencv-fisheye --max-export-error 0.5: exit $? $(cat "$T/gate.err")"
echo "export_fit: ok"

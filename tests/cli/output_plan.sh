#!/usr/bin/env bash
# Every command's output plan is checked, all of it, before any work: an output that is an
# input (the same path, another spelling, a symlink, a hard link) is refused with one line and
# exit 2 and the input stays as it was (undistort, validate, a rig); undistort checks --maps
# before writing any image; batch never removes a data set as an earlier run's output; ROS
# camera_info names that YAML 1.1 would read as null or a boolean are quoted (PyYAML and
# cv2.FileStorage read the names).
set -euo pipefail
DECAL=$1
SRC=$2
CORNERS=$SRC/samples/opencv-left/corners.vnl
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$T"
B=(--board 9x6 --spacing 25mm --image-size 640x480)
"$DECAL" calibrate --corners "$CORNERS" "${B[@]}" -o cal.yaml --quiet
cp cal.yaml keep.yaml
mkdir in
for n in a b; do { printf 'P5\n640 480\n255\n'; head -c 307200 /dev/zero; } > "in/$n.pgm"; done
cp in/b.pgm b-keep.pgm

# refused WHAT PATTERN CMD...: exit 2, one line containing PATTERN
refused() {
  local what=$1 pattern=$2
  shift 2
  local rc=0
  "$@" >out.txt 2>err.txt || rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat err.txt))"
  grep -qF -- "$pattern" err.txt || fail "$what: message '$(cat err.txt)' lacks '$pattern'"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$what: more than one line: $(cat err.txt)"
}
calib_kept() { cmp -s cal.yaml keep.yaml || fail "$1: the calibration was replaced"; }

# ---- undistort --maps onto its --calib, under every name of the file
mkdir sub
ln -s cal.yaml soft.yaml
ln cal.yaml hard.yaml
for maps in cal.yaml ./cal.yaml sub/../cal.yaml "$T/cal.yaml" soft.yaml hard.yaml; do
  refused "--maps $maps" "$maps: --maps: refusing to overwrite the input --calib cal.yaml" \
    "$DECAL" undistort --calib cal.yaml --maps "$maps" --quiet
  calib_kept "--maps $maps"
done
[ -L soft.yaml ] || fail "the symlink was replaced"

# ---- --maps in a missing folder: refused before any image is written
refused "--maps in a missing folder" "missing/m.yaml: --maps: cannot write: folder missing" \
  "$DECAL" undistort --calib cal.yaml --out-dir o --maps missing/m.yaml --quiet in/a.pgm
[ ! -e o ] || fail "undistort wrote into --out-dir although --maps cannot be written: $(ls -R o)"

# ---- an undistorted image that would land on an input (through a link in --out-dir)
mkdir o2
ln -s ../in/b.pgm o2/a.pgm
refused "image onto another image" "o2/a.pgm: --out-dir: refusing to overwrite the input IMAGE in/b.pgm" \
  "$DECAL" undistort --calib cal.yaml --out-dir o2 --quiet in/a.pgm in/b.pgm
[ -L o2/a.pgm ] && cmp -s in/b.pgm b-keep.pgm || fail "an input image was replaced"
[ ! -e o2/b.pgm ] || fail "an image was written before the plan was refused"
mkdir o3
ln cal.yaml o3/a.pgm
refused "image onto --calib" "o3/a.pgm: --out-dir: refusing to overwrite the input --calib cal.yaml" \
  "$DECAL" undistort --calib cal.yaml --out-dir o3 --quiet in/a.pgm
calib_kept "image onto --calib"
"$DECAL" undistort --calib cal.yaml --out-dir new/dir --quiet in/a.pgm in/b.pgm
[ -s new/dir/a.pgm ] && [ -s new/dir/b.pgm ] || fail "a good undistort into a new folder wrote nothing"

# ---- validate: --report onto its --calib, refused before the mrcal run
refused "validate --report = --calib" "./cal.yaml: --report: refusing to overwrite the input --calib cal.yaml" \
  "$DECAL" validate --calib cal.yaml --corners "$CORNERS" "${B[@]}" --report ./cal.yaml
calib_kept "validate --report"

# ---- a rig's -o onto one of its images, refused before detection
mkdir rig
cp in/a.pgm rig/l1.pgm && cp in/a.pgm rig/r1.pgm && cp in/a.pgm l1-keep.pgm
refused "rig -o onto an image" "rig/l1.pgm: -o: refusing to overwrite the input --camera rig/l*.pgm rig/l1.pgm" \
  "$DECAL" calibrate --camera 'rig/l*.pgm' --camera 'rig/r*.pgm' --board 9x6 --spacing 25mm -o rig/l1.pgm --quiet
cmp -s rig/l1.pgm l1-keep.pgm || fail "calibrate replaced a rig image"

# ---- batch: a camera's -plots folder of an earlier run is never a data set
mkdir -p d/cam d/cam-plots
cp "$CORNERS" d/cam/corners.vnl
cp "$CORNERS" d/cam-plots/corners.vnl
refused "batch, a data set as a -plots folder" "d/cam-plots: --out-dir: refusing to remove the data set d/cam-plots" \
  "$DECAL" batch --out-dir d "${B[@]}" --quiet d/cam d/cam-plots
[ -f d/cam-plots/corners.vnl ] || fail "batch removed a data set"
mkdir d2
ln d/cam/corners.vnl d2/cam.yaml
refused "batch, an output linked to a data set's corners" \
  "d2/cam.yaml: --out-dir: refusing to overwrite the input DATASET_DIR" \
  "$DECAL" batch --out-dir d2 "${B[@]}" --quiet d/cam
cmp -s d/cam/corners.vnl "$CORNERS" && [ -f d2/cam.yaml ] || fail "batch replaced a corner file"

# ---- ROS camera_info: names YAML 1.1 reads as another type are quoted
for name in null yes Off 1e3 'a: b'; do
  "$DECAL" calibrate --corners "$CORNERS" "${B[@]}" -o "$name.yaml" --ros-camera-info "ros-$name.yaml" --quiet
done
/usr/bin/python3 - <<'PYEOF' || fail "ROS camera_name check"
import yaml, cv2
expected = {'null': 'null', 'yes': 'yes', 'Off': 'Off', '1e3': 'camera_1e3', 'a: b': 'a__b'}
for stem, name in expected.items():
    path = 'ros-%s.yaml' % stem
    got = yaml.safe_load(open(path))['camera_name']
    assert got == name, (path, repr(got))
    # cv::FileStorage wants a %YAML directive, which ROS files do not have
    fs = cv2.FileStorage('%YAML:1.0\n' + open(path).read(), cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
    assert fs.getNode('camera_name').string() == name, (path, fs.getNode('camera_name').string())
    assert fs.getNode('image_width').real() == 640
PYEOF
echo "output_plan.sh: ok"

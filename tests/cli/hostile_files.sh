#!/usr/bin/env bash
# Files that crashed the readers are bad input now (exit 2, one line naming the file): a
# YAML nested 50 000 deep (map, locate-line, validate --calib) and truncated or
# comment-only .cameramodel files (validate --calib).
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$T"
F=(--board 11x8 --spacing 20mm --image-size 640x480)
"$DECAL" simulate --lens stereographic --fx 400 "${F[@]}" --noise 0.1 --images 6 --test-images 0 --out sim

# expect_bad FILE CMD...: exit 2 and one line starting with "decal: FILE"
expect_bad() {
  local file=$1 rc=0
  shift
  "$@" </dev/null >out.txt 2>err.txt || rc=$?
  [ "$rc" -eq 2 ] || fail "$file: $* exited $rc, expected 2 ($(head -c 300 err.txt))"
  [ "$(wc -l <err.txt)" -eq 1 ] && grep -q "^decal: $file" err.txt || fail "$file: message: $(head -c 300 err.txt)"
}
python3 -c "print('%YAML:1.0\na: ' + '{b: '*50000 + '1' + '}'*50000)" > deep.yaml
python3 -c "print('%YAML:1.0\na: ' + '['*50000 + ']'*50000)" > deep-seq.yaml
python3 -c "print('<?xml version=\"1.0\"?>\n<opencv_storage>' + '<a>'*50000 + '</opencv_storage>')" > deep.xml
for f in deep.yaml deep-seq.yaml deep.xml; do
  expect_bad $f "$DECAL" map --calib $f --undistort
  expect_bad $f "$DECAL" locate-line --calib $f --camera-from-world 0,0,0,0,0,1000 --world 0,0 100,0 \
    --pixels 300,300 400,300
done
expect_bad deep.yaml "$DECAL" validate --calib deep.yaml --corners sim/corners.vnl "${F[@]}"

printf '%040d' 0 | tr 0 '#' > hashes.cameramodel
"$DECAL" calibrate --quiet --method zhang --corners sim/corners.vnl "${F[@]}" -o g.yaml --cameramodel g.cameramodel
head -c 300 g.cameramodel > cut.cameramodel  # ends inside a comment line
{ cat g.cameramodel; printf '# a last comment without newline'; } > tail.cameramodel
for f in hashes.cameramodel cut.cameramodel tail.cameramodel; do
  expect_bad $f "$DECAL" validate --calib $f --corners sim/corners.vnl "${F[@]}"
done
echo "hostile_files.sh: ok"

#!/usr/bin/env bash
# Image inputs, the same rules for every command: one reader (a truncated JPEG, a JPEG whose
# data libjpeg calls corrupt, a PNG with a CRC error are refused with decal's one line and
# nothing of the codec's, --quiet too, in undistort, detect and calibrate --images; a harmless
# codec warning becomes decal's warning line);
# undistort keeps alpha and 16-bit depth (every channel remapped as the 8-bit ones); a view
# given twice (same folder twice, another spelling, hard link, symbolic link, a copy, the same
# corners under another name, in calibrate, detect, batch and a rig) exits 2 naming both;
# a folder's dangling or looping symbolic link is named whatever the folder's size (4 or 12
# images, so the listing order differs); `decal detect DIR` writes what the files give.
set -euo pipefail
DECAL=$1
SRC=$2
IMG=/work/shared/data/opencv-samples-left/original
[ -f "$SRC/samples/opencv-left/original/left01.jpg" ] && IMG="$SRC/samples/opencv-left/original"
CORNERS=$SRC/samples/opencv-left/corners.vnl
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$SRC/tests/support/cli_checks.sh"
cd "$T"

refused() {  # refused NAME PATTERN CMD...: exit 2, exactly one line on stderr, matching PATTERN
  local name=$1 pattern=$2
  shift 2
  set +e
  "$DECAL" "$@" >out.txt 2>err.txt
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat err.txt))"
  grep -Eq -- "$pattern" err.txt || fail "$name: message lacks '$pattern': $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$name: not one line: $(cat err.txt)"
  grep -q '^decal: ' err.txt || fail "$name: not decal's line: $(cat err.txt)"
}

"$DECAL" calibrate --corners "$CORNERS" --board 9x6 --spacing 25mm --image-size 640x480 -o left.yaml --quiet
mkdir in
for i in 01 02 03 04 05 06 07 08 09 11 12 13; do cp "$IMG/left$i.jpg" in/; done
head -c 20000 in/left01.jpg >trunc.jpg
{ head -c 20000 in/left01.jpg; printf '\377\331'; } >corrupt.jpg  # entropy data cut, EOI kept
/usr/bin/python3 - "$IMG" <<'PYEOF'
import sys, cv2, numpy as np
img = cv2.imread(sys.argv[1] + '/left01.jpg', cv2.IMREAD_COLOR)
ok, png = cv2.imencode('.png', img)
b = bytearray(png.tobytes())
i = b.find(b'IDAT') + 4 + 100  # a byte inside the first IDAT chunk's data
b[i] ^= 0x55
open('crc.png', 'wb').write(bytes(b))
rng = np.random.default_rng(3)
alpha = rng.integers(0, 256, img.shape[:2], dtype=np.uint8)
cv2.imwrite('rgba.png', np.dstack([img, alpha]))
cv2.imwrite('bgr.png', img)
cv2.imwrite('alpha.png', alpha)
cv2.imwrite('deep.png', img.astype(np.uint16) * 256 + rng.integers(0, 256, img.shape, dtype=np.uint16))
import struct, zlib
ok, small = cv2.imencode('.png', np.full((8, 8), 128, np.uint8))
small = small.tobytes()
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
at = small.find(b'IDAT') - 4  # an ICC profile too short to use: libpng warns, the pixels are whole
open('iccp.png', 'wb').write(small[:at] + chunk(b'iCCP', b'junk\0\0' + zlib.compress(b'x' * 200)) + small[at:])
PYEOF

# --- 1. one reader: truncated, corrupt, CRC error; --quiet too; no output written ---
for q in "" --quiet; do
  refused "undistort truncated $q" "^decal: trunc.jpg: truncated JPEG image" undistort --calib left.yaml --out-dir o1 $q trunc.jpg
  refused "undistort corrupt $q" "^decal: corrupt.jpg: corrupt image \(the decoder says: Corrupt JPEG data" \
    undistort --calib left.yaml --out-dir o1 $q corrupt.jpg
  refused "undistort crc $q" "^decal: crc.png: corrupt PNG image \(CRC error in its IDAT chunk\)" \
    undistort --calib left.yaml --out-dir o1 $q crc.png
  refused "detect corrupt $q" "^decal: corrupt.jpg: corrupt image" detect --board 9x6 -o d1.vnl $q corrupt.jpg in/left01.jpg
  refused "calibrate corrupt $q" "^decal: corrupt.jpg: corrupt image" \
    calibrate --board 9x6 --spacing 25mm -o c1.yaml $q --images corrupt.jpg in/left01.jpg in/left02.jpg in/left03.jpg
done
[ ! -e o1 ] && [ ! -e d1.vnl ] && [ ! -e c1.yaml ] || fail "an output was written from a corrupt image"
# A harmless codec warning: decal's warning line (none under --quiet), the image used.
"$DECAL" detect --board 9x6 -o w.vnl iccp.png 2>err.txt || fail "iCCP warning: exit $?"
grep -qx "decal: warning: iccp.png: the decoder says: libpng warning: iCCP: too short" err.txt &&
  ! grep -qv '^decal: ' err.txt || fail "iCCP warning: $(cat err.txt)"
"$DECAL" detect --board 9x6 -o w.vnl --quiet iccp.png 2>err.txt && [ ! -s err.txt ] || fail "iCCP --quiet: $(cat err.txt)"
echo "ok   corrupt images refused with one line, codec warnings in decal's"

# --- 2. undistort keeps alpha and 16-bit depth: every channel remapped as the 8-bit ones ---
"$DECAL" undistort --calib left.yaml --out-dir o2 --quiet rgba.png bgr.png alpha.png deep.png
/usr/bin/python3 - <<'PYEOF' || fail "channels and depth"
import cv2, numpy as np
rgba, bgr, alpha, deep = (cv2.imread('o2/' + n, cv2.IMREAD_UNCHANGED) for n in ['rgba.png', 'bgr.png', 'alpha.png', 'deep.png'])
assert rgba.dtype == np.uint8 and rgba.shape == (480, 640, 4), (rgba.dtype, rgba.shape)
assert (rgba[:, :, :3] == bgr).all() and (rgba[:, :, 3] == alpha).all()
assert alpha.std() > 30  # the random alpha, not a constant 255
assert deep.dtype == np.uint16 and deep.shape == (480, 640, 3), (deep.dtype, deep.shape)
assert np.abs(deep / 256.0 - bgr).max() < 2.5 and (deep % 256 != 0).mean() > 0.5  # 16 bits of content kept
PYEOF
echo "ok   undistort keeps alpha and 16 bits"

# --- 3. the same view twice ---
C=(calibrate --board 9x6 --spacing 25mm -o c3.yaml --quiet)
mkdir four && cp in/left0[1-4].jpg four/
refused "folder twice" "^decal: four/left01.jpg: image given twice" "${C[@]}" --images four four
refused "other spelling" "^decal: ./four/left02.jpg: is the same file as four/left02.jpg" \
  "${C[@]}" --images four/left01.jpg four/left02.jpg ./four/left02.jpg four/left03.jpg
ln four/left01.jpg hard.jpg
refused "hard link" "^decal: hard.jpg: is the same file as four/left01.jpg" "${C[@]}" --images four hard.jpg
ln -s four/left02.jpg soft.jpg
refused "symbolic link" "^decal: soft.jpg: is the same file as four/left02.jpg" "${C[@]}" --images four soft.jpg
cp four/left03.jpg copy.jpg
refused "copy" "^decal: copy.jpg: has the same content as four/left03.jpg \(image given twice\)" "${C[@]}" --images four copy.jpg
refused "detect copy" "^decal: copy.jpg: has the same content as four/left03.jpg" detect --board 9x6 -o d3.vnl four copy.jpg
{ cat "$CORNERS"; grep '^left01.jpg ' "$CORNERS" | sed 's/^left01.jpg/again.jpg/'; } >again.vnl
refused "corners again" "^decal: again.vnl:[0-9]+: image 'again.jpg' has the same corners as image 'left01.jpg' \(again.vnl:[0-9]+\)" \
  calibrate --corners again.vnl --board 9x6 --spacing 25mm --image-size 640x480 -o c3.yaml
{ echo '# filename x y level'; grep -E '^left0[1-3]\.jpg ' "$CORNERS"; grep -E '^left0[1-3]\.jpg ' "$CORNERS" | sed 's/^left/right/'; } >rigdup.vnl
refused "rig corners: one view in two cameras" "^decal: rigdup.vnl:[0-9]+: image 'right01.jpg' has the same corners as image 'left01.jpg'" \
  calibrate --corners rigdup.vnl --camera 'left*.jpg' --camera 'right*.jpg' --board 9x6 --spacing 25mm --image-size 640x480 -o rig.yaml
mkdir cama camb && for i in 1 2; do cp four/left0$i.jpg cama/; cp four/left0$i.jpg camb/right0$i.jpg; done
refused "rig cameras share an image" "^decal: camb/right01.jpg: has the same content as cama/left01.jpg" \
  calibrate --camera cama --camera camb --board 9x6 --spacing 25mm -o rig.yaml --quiet
mkdir -p sets/dup && cp four/* sets/dup/ && cp four/left01.jpg sets/dup/left00.jpg
"$DECAL" batch --out-dir b3 --board 9x6 --spacing 25mm sets/dup >/dev/null 2>&1 && fail "batch accepted a repeated image"
grep -q 'has the same content as' b3/dup.log || fail "batch: $(cat b3/dup.log)"
[ ! -e c3.yaml ] && [ ! -e d3.vnl ] && [ ! -e rig.yaml ] || fail "an output was written from repeated views"
echo "ok   views given twice refused"

# --- 4. a folder's bad entry is named, whatever the folder's size ---
mkdir twelve && cp in/*.jpg twelve/
for d in four twelve; do
  ln -s nowhere.jpg $d/zz-dangling.jpg
  refused "dangling in $d" "^decal: $d/zz-dangling.jpg: is a dangling symbolic link" detect --board 9x6 -o d4.vnl $d
  refused "dangling in $d (calibrate)" "^decal: $d/zz-dangling.jpg: is a dangling symbolic link" "${C[@]}" --images $d
  rm $d/zz-dangling.jpg
  ln -s aa-loop.jpg $d/aa-loop.jpg
  refused "loop in $d" "^decal: $d/aa-loop.jpg: is a symbolic link that cannot be followed" "${C[@]}" --images $d
  rm $d/aa-loop.jpg
done
echo "ok   bad folder entries named"

# --- 5. decal detect DIR = the files one by one ---
"$DECAL" detect --board 9x6 -o dir.vnl --quiet four
"$DECAL" detect --board 9x6 -o files.vnl --quiet four/left01.jpg four/left02.jpg four/left03.jpg four/left04.jpg
cmp dir.vnl files.vnl || fail "detect DIR differs from the files"
[ "$(grep -c ' ' dir.vnl)" -gt 200 ] || fail "detect DIR found too few corners"
echo "ok   detect DIR"
echo "image_inputs: ok"

#!/usr/bin/env bash
# End-to-end: inputs that used to give a wrong answer with exit 0, or the wrong message,
# now exit 2 with one line naming the problem (or are read as mrcal reads them).
# Usage: bash bad_input.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: bad_input.sh DECAL_BINARY SOURCE_DIR}
SRC=${2:?usage: bad_input.sh DECAL_BINARY SOURCE_DIR}
DECAL=$(realpath "$DECAL"); SRC=$(realpath "$SRC")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
B=(--board 11x8 --spacing 20mm)
"$DECAL" simulate --lens stereographic --fx 400 "${B[@]}" --image-size 640x480 --noise 0.1 --out sim >/dev/null 2>&1 ||
  { echo "FAIL: simulate"; exit 1; }
C=sim/corners.vnl

# expect_input_error NAME PATTERN CMD...: exit 2, one stderr line matching PATTERN (grep -E), no stdout
expect_input_error() {
  local name=$1 pattern=$2
  shift 2
  "$@" >out.txt 2>err.txt
  local rc=$?
  if [ $rc -ne 2 ] || [ "$(wc -l <err.txt)" -ne 1 ] || ! grep -qE -- "$pattern" err.txt; then
    fail "$name: exit $rc, stderr: $(head -c 400 err.txt)"
  else
    echo "ok   $name: $(cat err.txt)"
  fi
}
same_yaml() { diff <(grep -v calibration_time "$1") <(grep -v calibration_time "$2") >/dev/null; }
cal() { "$DECAL" calibrate --quiet "$@"; }

# --- corners against --image-size (too small, transposed, 1x1) ---
expect_input_error small "^decal: $C:[0-9]+: corner \(.*\) of image 'train-[0-9]+.png' is outside the 320x240 image" \
  cal --corners $C "${B[@]}" --image-size 320x240 -o a.yaml
expect_input_error transposed "^decal: $C:[0-9]+: corner .* outside the 480x640 image" \
  cal --corners $C "${B[@]}" --image-size 480x640 -o a.yaml
expect_input_error one_pixel "^decal: $C:4: corner .* outside the 1x1 image" cal --corners $C "${B[@]}" --image-size 1x1 -o a.yaml
awk '!/^#/ && $2 != "-" { $2 += 300 } 1' sim/test-corners.vnl >shifted.vnl
expect_input_error test_corners "^decal: shifted.vnl:[0-9]+: corner .* outside the 640x480 image" \
  cal --corners $C "${B[@]}" --image-size 640x480 --test-corners shifted.vnl -o a.yaml
[ -e a.yaml ] && fail "an output was written on bad input"

# --- level '-' is a corner to ignore (mrcal): same result as writing it missing ---
awk '!/^#/ && NR % 7 == 0 { $4 = "-" } 1' $C >culled.vnl
awk '!/^#/ && NR % 7 == 0 { $2 = "-"; $3 = "-"; $4 = "-" } 1' $C >missing.vnl
cal --corners culled.vnl "${B[@]}" --image-size 640x480 -o culled.yaml || fail "culled: exit $?"
cal --corners missing.vnl "${B[@]}" --image-size 640x480 -o missing.yaml || fail "missing: exit $?"
same_yaml culled.yaml missing.yaml && echo "ok   culled corners are ignored" || fail "level '-' corners were used"
grep -q ' - - -$' missing.vnl && ! grep -qE ' [0-9.e+-]+ [0-9.e+-]+ -$' sim/corners.vnl || fail "simulate wrote a '-' level"

# --- the same corners twice ---
ln -s sim/corners.vnl link.vnl
expect_input_error same_path "^decal: $C: corner file given twice" cal --corners $C --corners $C "${B[@]}" --image-size 640x480 -o a.yaml
expect_input_error same_inode "^decal: link.vnl: is the same file as $C" cal --corners $C --corners link.vnl "${B[@]}" --image-size 640x480 -o a.yaml
cp $C copy.vnl
expect_input_error image_in_two_files "^decal: copy.vnl:[0-9]+: image 'train-000.png' is also in $C \(line [0-9]+\)" \
  cal --corners $C --corners copy.vnl "${B[@]}" --image-size 640x480 -o a.yaml

# --- views the pipeline cannot use: 4-7 corners (decoupled), all on one row ---
awk '!/^#/ && $1 == "train-001.png" { n++; if (n > 3 && n != 12 && n != 13) { $2 = "-"; $3 = "-"; $4 = "-" } } 1' $C >five.vnl
expect_input_error five_corners "^decal: five.vnl:[0-9]+: image 'train-001.png' has only 5 detected corners, at least 8 needed" \
  cal --corners five.vnl "${B[@]}" --image-size 640x480 -o a.yaml
cal --corners five.vnl "${B[@]}" --image-size 640x480 --method zhang -o z.yaml || fail "zhang with a 5-corner view: exit $?"
awk '!/^#/ && $1 == "train-001.png" { n++; if (n > 11) { $2 = "-"; $3 = "-"; $4 = "-" } } 1' $C >row.vnl
expect_input_error one_row "^decal: row.vnl:[0-9]+: image 'train-001.png': its detected corners lie on one board row" \
  cal --corners row.vnl "${B[@]}" --image-size 640x480 -o a.yaml

# --- a board that does not match the corners ---
expect_input_error board_22x4 "the corners do not match the 22x4 board" \
  cal --corners $C --board 22x4 --spacing 20mm --image-size 640x480 -o a.yaml
expect_input_error board_8x11 "the corners do not match the 8x11 board" \
  cal --corners $C --board 8x11 --spacing 20mm --image-size 640x480 -o a.yaml
expect_input_error correct_22x4 "the corners do not match the 22x4 board" \
  "$DECAL" correct --corners $C --board 22x4 --spacing 20mm --image-size 640x480 -o c.vnl
awk 'BEGIN { srand(3) } !/^#/ { print rand(), $0; next } { print "0", $0 }' $C | sort -s -k2,2 -k1,1n | cut -d' ' -f2- >shuffled.vnl
expect_input_error shuffled "the corners do not match the 11x8 board" \
  cal --corners shuffled.vnl "${B[@]}" --image-size 640x480 -o a.yaml

# --- limits and long input in messages ---
long=$(head -c 20000 /dev/zero | tr '\0' 7)
sed "5s/ 0\$/ $long/" $C >long.vnl
expect_input_error long_line "^decal: long.vnl:5: line longer than 8192 bytes" cal --corners long.vnl "${B[@]}" --image-size 640x480 -o a.yaml
expect_input_error long_token "is not an integer" cal --corners $C "${B[@]}" --image-size "${long}x480" -o a.yaml
[ "$(wc -c <err.txt)" -lt 300 ] || fail "long_token: a $(wc -c <err.txt)-byte message"
expect_input_error long_method "^decal: --method: '7+\\.\\.\\. \\([0-9]+ bytes\\)" cal --corners $C "${B[@]}" --image-size 640x480 --method "$long" -o a.yaml
[ "$(wc -c <err.txt)" -lt 1100 ] || fail "long_method: a $(wc -c <err.txt)-byte message"
expect_input_error image_pixels "^decal: --image-size: '20000x20000' is more than decal's limit of 100 Mpixel" \
  cal --corners $C "${B[@]}" --image-size 20000x20000 -o a.yaml
{ echo '# filename x y level'; awk 'BEGIN { for (i = 0; i <= 100000; i++) print "i" i, "- - -" }'; } >many.vnl
expect_input_error many_views "^decal: many.vnl:100002: more than 100000 images in all" cal --corners many.vnl "${B[@]}" --image-size 640x480 -o a.yaml

# --- flags: --help, -h, --flag=value, --spacing without unit, -o in messages ---
for c in calibrate correct map locate-line validate simulate batch detect; do
  for h in --help -h; do
    "$DECAL" $c $h >out.txt 2>err.txt && head -1 out.txt | grep -q "^usage: decal $c" && [ ! -s err.txt ] ||
      fail "decal $c $h: $(head -1 out.txt) $(head -1 err.txt)"
  done
done
"$DECAL" calibrate --corners $C --help >out.txt && grep -q '^usage: decal calibrate' out.txt || fail "--help after flags"
cal --corners=$C --board=11x8 --spacing=20 --units=mm --image-size=640x480 -o eq.yaml || fail "--flag=value: exit $?"
cal --corners $C "${B[@]}" --image-size 640x480 -o ref.yaml
same_yaml eq.yaml ref.yaml && echo "ok   --flag=value, --spacing 20 --units mm" || fail "--flag=value or --units gave another result"
expect_input_error units_differ "give different units" cal --corners $C --board 11x8 --spacing 20mm --units cm --image-size 640x480 -o a.yaml
expect_input_error switch_value "flag --quiet takes no value" "$DECAL" calibrate --quiet=1 --corners $C "${B[@]}" --image-size 640x480 -o a.yaml
expect_input_error missing_o "^decal: decal correct: missing -o \(" "$DECAL" correct --corners $C "${B[@]}" --image-size 640x480

# --- numbers: a subnormal is finite ---
printf '1e-320 2\n320 240\n' | "$DECAL" map --calib ref.yaml --undistort >out.txt 2>err.txt &&
  [ "$(wc -l <out.txt)" = 2 ] && echo "ok   map takes 1e-320" || fail "map 1e-320: $(cat err.txt)"
expect_input_error map_overflow "'1e999' is not a finite number" sh -c "echo '1e999 2' | '$DECAL' map --calib ref.yaml --undistort"

# --- YAML: a named model without its parameters; image names YAML reads specially ---
awk '/^distortion_params:/ { skip = 1; next } skip && /^[a-z_]+:/ { skip = 0 } !skip' ref.yaml >noparams.yaml
expect_input_error no_params "^decal: noparams.yaml: missing key distortion_params" sh -c "echo '1 2' | '$DECAL' map --calib noparams.yaml --undistort"
sed 's/^train-\([0-9]*\)/[train-\1/; s/^\[train-00[02]/{train-00&/' $C | sed 's/^{train-00\[train-/{train-/' >brackets.vnl
cal --corners brackets.vnl "${B[@]}" --image-size 640x480 -o brackets.yaml || fail "brackets: exit $?"
echo '1 2' | "$DECAL" map --calib brackets.yaml --undistort >/dev/null 2>err.txt && grep -q '"\[train-001.png"' brackets.yaml &&
  grep -q '"{train-000.png"' brackets.yaml && echo "ok   names with [ and { round-trip" || fail "brackets: $(cat err.txt)"

# --- locate-line: a segment whose length the pixels contradict ---
# camera 1.5 m above the ground looking down; ideal pixels of A (0.2, 0.1), B (-0.3, 0.4) m
read -r fx cx fy cy <<<"$(awk '/^camera_matrix:/ { m = 1 } m && /data:/ { gsub(/[][,]/, " "); d = $0; getline; d = d " " $0; split(d, v, " "); print v[2], v[4], v[6], v[7]; exit }' ref.yaml)"
awk -v fx="$fx" -v cx="$cx" -v fy="$fy" -v cy="$cy" 'BEGIN { printf "%.17g %.17g\n%.17g %.17g\n", cx + fx * 0.2 / 1.5, cy - fy * 0.1 / 1.5, cx - fx * 0.3 / 1.5, cy - fy * 0.4 / 1.5 }' |
  "$DECAL" map --calib ref.yaml --distort >pix.txt || fail "map --distort"
PA=$(sed -n 1p pix.txt | tr ' ' ,)
PB=$(sed -n 2p pix.txt | tr ' ' ,)
LL=(locate-line --calib ref.yaml --camera-from-world 3.141592653589793,0,0,0,0,1.5 --pixels "$PA" "$PB")
"$DECAL" "${LL[@]}" --world 0.2,0.1 -0.3,0.4 >out.txt 2>err.txt || fail "locate-line consistent: $(cat err.txt)"
expect_input_error line_in_mm "^decal: --world: the segment A-B is 583.095 long, but its --pixels meet the ground 0.583" \
  "$DECAL" "${LL[@]}" --world 200,100 -300,400

# --- detect: missing, truncated, too large, the same image twice ---
IMG=$SRC/samples/opencv-left/original
if [ -f "$IMG/left01.jpg" ]; then
  cp "$IMG/left01.jpg" "$IMG/left02.jpg" .
  head -c 20000 left01.jpg >trunc.jpg
  D=(detect --board 9x6 --spacing 25mm -o d.vnl)
  expect_input_error detect_missing "^decal: nothere.png: cannot open image \(No such file or directory\)" "$DECAL" "${D[@]}" left01.jpg nothere.png
  expect_input_error detect_truncated "^decal: trunc.jpg: truncated JPEG image" "$DECAL" "${D[@]}" left01.jpg trunc.jpg
  expect_input_error detect_twice "^decal: left01.jpg: image given twice" "$DECAL" "${D[@]}" left01.jpg left02.jpg left01.jpg
  ln -s left01.jpg l1.jpg
  expect_input_error detect_twice_link "^decal: l1.jpg: is the same file as left01.jpg" "$DECAL" "${D[@]}" left01.jpg l1.jpg
  /usr/bin/python3 -c "
import struct, zlib
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
open('huge.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 20000, 20000, 8, 0, 0, 0, 0))
                             + chunk(b'IDAT', zlib.compress(b'\0' * 1000)) + chunk(b'IEND', b''))"
  expect_input_error detect_huge "^decal: huge.png: PNG image of 20000x20000 pixels, more than decal's limit of 100 Mpixel" "$DECAL" "${D[@]}" huge.png
  [ -e d.vnl ] && fail "detect wrote d.vnl on bad input"
fi

[ $failures -eq 0 ] && echo "bad_input: ok" || { echo "bad_input: $failures failed"; exit 1; }

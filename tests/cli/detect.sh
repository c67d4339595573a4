#!/usr/bin/env bash
# decal detect end to end: corners.vnl rows, a board-less image -> "FILE - - -" + warning,
# an unreadable image -> exit 2 naming it and no output file.
set -euo pipefail
DECAL=$1
SRC=$2
IMG=/work/shared/data/opencv-samples-left/original
[ -f "$SRC/samples/opencv-left/original/left01.jpg" ] && IMG="$SRC/samples/opencv-left/original"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# a 64x48 black PGM: readable, no board
{ printf 'P5\n64 48\n255\n'; head -c 3072 /dev/zero; } > "$T/blank.pgm"
cp "$IMG/left01.jpg" "$IMG/left02.jpg" "$T/"
cd "$T"
"$DECAL" detect --board 9x6 --spacing 25mm left01.jpg blank.pgm left02.jpg -o corners.vnl 2> err.txt \
  || fail "detect exited $?"
grep -q 'blank.pgm' err.txt || fail "no warning for blank.pgm: $(cat err.txt)"
grep -q '^# filename x y level$' corners.vnl || fail "no legend"
[ "$(grep -c '^left01.jpg ' corners.vnl)" -eq 54 ] || fail "left01 rows"
[ "$(grep -c '^left02.jpg ' corners.vnl)" -eq 54 ] || fail "left02 rows"
grep -qx 'blank.pgm - - -' corners.vnl || fail "no 'blank.pgm - - -' row"
# first corner of left01 as in the sample file (244.4, 94.1), to 0.1 px
awk '$1=="left01.jpg"{ if (($2-244.405)^2+($3-94.137)^2 > 0.01) exit 1; exit 0 }' corners.vnl \
  || fail "left01 first corner: $(grep -m1 '^left01' corners.vnl)"
# --quiet: no warning
"$DECAL" detect --quiet --board 9x6 --spacing 25mm blank.pgm left01.jpg left02.jpg -o q.vnl 2> err2.txt
[ ! -s err2.txt ] || fail "--quiet still printed: $(cat err2.txt)"

# unreadable image -> exit 2, names the file, writes nothing
echo "not an image" > broken.jpg
set +e
"$DECAL" detect --board 9x6 --spacing 25mm left01.jpg broken.jpg -o out.vnl 2> err3.txt
rc=$?
set -e
[ $rc -eq 2 ] || fail "broken image: exit $rc, expected 2"
grep -q 'broken.jpg' err3.txt || fail "error does not name broken.jpg: $(cat err3.txt)"
[ ! -e out.vnl ] || fail "out.vnl written despite the error"
ls | grep -q '\.tmp\.' && fail "temporary file left behind"
# missing file likewise
set +e
"$DECAL" detect --board 9x6 --spacing 25mm nosuch.png -o out.vnl 2> err4.txt; rc=$?
set -e
[ $rc -eq 2 ] && grep -q nosuch.png err4.txt || fail "missing image: exit $rc $(cat err4.txt)"
# no image, no -o
set +e
"$DECAL" detect --board 9x6 --spacing 25mm -o out.vnl 2>/dev/null; rc1=$?
"$DECAL" detect --board 9x6 --spacing 25mm left01.jpg 2>/dev/null; rc2=$?
set -e
[ $rc1 -eq 2 ] && [ $rc2 -eq 2 ] || fail "usage errors: $rc1 $rc2"
echo "detect.sh: ok"

#!/usr/bin/env bash
# `cmake --install` of the build tree that holds DECAL_BINARY, into a temporary prefix: the
# installed decal (bin/decal, LIBDIR/decal/libdecal_*.so) runs without the build tree, gives the
# same YAML as the built one on samples/opencv-left, loads the image module (detect) and the
# validate plug-in (validate against its own .cameramodel, no mrcal run).
# Usage: bash install.sh DECAL_BINARY SOURCE_DIR   (CMAKE: the cmake to run, default cmake)
set -u
DECAL=${1:?usage: install.sh DECAL_BINARY SOURCE_DIR}
SRC=${2:?usage: install.sh DECAL_BINARY SOURCE_DIR}
BUILD=$(cd "$(dirname "$DECAL")" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$SRC/tests/support/cli_checks.sh"

"${CMAKE:-cmake}" --install "$BUILD" --prefix "$TMP/prefix" > "$TMP/install.log" ||
  fail "cmake --install: $(tail -1 "$TMP/install.log")"
BIN="$TMP/prefix/bin/decal"
[ -x "$BIN" ] || fail "no bin/decal in the prefix"
core=$(find "$TMP/prefix" -name libdecal_core.so)
[ -n "$core" ] || fail "no libdecal_core.so in the prefix"
LIB=$(dirname "$core")
[ "$(basename "$LIB")" = decal ] || fail "libdecal_core.so in $LIB, not in LIBDIR/decal"
for m in libdecal_imageio.so libdecal_validate.so; do
  [ -f "$LIB/$m" ] || fail "no $m beside libdecal_core.so"
done
# The installed files name no directory of the build tree.
for f in "$BIN" "$LIB"/*.so; do
  ! grep -q "$BUILD" <(readelf -d "$f") || fail "$(basename "$f") keeps a RUNPATH into the build tree"
done
# The prefix alone: a copy of it elsewhere, the build tree out of the loader's reach.
mv "$TMP/prefix" "$TMP/moved"
BIN="$TMP/moved/bin/decal"
"$BIN" --version | grep -q '^decal ' || fail "installed decal --version"

BOARD=(--board 9x6 --spacing 25mm --image-size 640x480)
CORNERS="$SRC/samples/opencv-left/corners.vnl"
"$DECAL" calibrate --quiet --method decoupled --corners "$CORNERS" "${BOARD[@]}" -o "$TMP/built.yaml" ||
  fail "built decal calibrate exit $?"
"$BIN" calibrate --quiet --method decoupled --corners "$CORNERS" "${BOARD[@]}" -o "$TMP/installed.yaml" \
  --cameramodel "$TMP/installed.cameramodel" || fail "installed decal calibrate exit $?"
diff <(grep -v '^calibration_time:' "$TMP/built.yaml") <(grep -v '^calibration_time:' "$TMP/installed.yaml") \
  > /dev/null || fail "installed and built decal write different YAML"

# The image module (libdecal_imageio.so) from the installed library's directory.
"$BIN" detect --board 9x6 "$SRC/samples/opencv-left/original/left01.jpg" -o "$TMP/left01.vnl" \
  2> "$TMP/detect.err" || fail "installed decal detect exit $?: $(head -1 "$TMP/detect.err")"
[ "$(grep -vc '^#' "$TMP/left01.vnl")" = 54 ] || fail "installed decal detect: not 54 corners"

# The validate plug-in (libdecal_validate.so): the calibration against its own export.
"$BIN" validate --calib "$TMP/installed.yaml" --mrcal-model "$TMP/installed.cameramodel" --corners "$CORNERS" \
  "${BOARD[@]}" > "$TMP/validate.out" 2>&1 || fail "installed decal validate exit $?: $(head -1 "$TMP/validate.out")"
grep -q '^validate: PASS' "$TMP/validate.out" || fail "installed decal validate: $(head -1 "$TMP/validate.out")"
echo "install: OK"

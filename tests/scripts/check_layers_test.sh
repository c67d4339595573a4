#!/usr/bin/env bash
# scripts/check-layers.sh catches what it must: on a temporary copy of the source tree (never
# the tree itself) it passes, then fails naming each planted include that runs against the
# layer table of docs/architecture.md, and refuses a copy without the table.
#   usage: tests/scripts/check_layers_test.sh SRC_DIR
set -euo pipefail
SRC=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

copy=$TMP/tree
mkdir -p "$copy"
for d in core tool validate splined imageio fuzz bench docs scripts; do
  [ -e "$SRC/$d" ] && cp -r "$SRC/$d" "$copy/"
done
check() { bash "$copy/scripts/check-layers.sh" "$copy" >"$TMP/out" 2>&1; }

check || fail "the unchanged copy does not pass: $(cat "$TMP/out")"

# io is below calibrate; tool may not include validate/ (a dlopen-ed module); core/ names no folder.
printf '// planted\n#pragma once\n#include "core/calibrate/calibrate.h"\n' >"$copy/core/io/planted.h"
printf '#include "tool/args.h"\n#include "validate/validate.h"\n' >"$copy/tool/planted.cc"
printf '#include <vector>\n#include "core/camera/calibration.h"\n' >"$copy/core/planted.h"
rc=0
check || rc=$?
[ "$rc" = 1 ] || fail "exit $rc with planted violations, expected 1: $(cat "$TMP/out")"
for want in "core/io/planted.h:3: includes core/calibrate/calibrate.h, which core/io/ may not include" \
            "tool/planted.cc:2: includes validate/validate.h, which tool/ may not include" \
            "core/planted.h:2: includes core/camera/calibration.h, which core/ may not include"; do
  grep -qxF "$want" "$TMP/out" || fail "missing '$want' in: $(cat "$TMP/out")"
done
[ "$(grep -c 'may not include' "$TMP/out")" = 3 ] || fail "not exactly the 3 planted violations: $(cat "$TMP/out")"
grep -q 'tool/planted.cc:1' "$TMP/out" && fail "tool/ may include tool/: $(cat "$TMP/out")"

# A file in a folder the table has no row for.
rm "$copy/core/io/planted.h" "$copy/tool/planted.cc" "$copy/core/planted.h"
mkdir -p "$copy/core/unlisted"
printf '#include "core/board.h"\n' >"$copy/core/unlisted/x.h"
rc=0
check || rc=$?
[ "$rc" = 1 ] && grep -qF "core/unlisted/x.h:1: is in core/unlisted/, which has no row in the layer table" "$TMP/out" ||
  fail "an unlisted folder passes (exit $rc): $(cat "$TMP/out")"
rm -r "$copy/core/unlisted"

# Without the table there is nothing to check against.
sed -i 's/^## Layers$/## Something else/' "$copy/docs/architecture.md"
rc=0
check || rc=$?
[ "$rc" = 2 ] || fail "exit $rc without the table, expected 2: $(cat "$TMP/out")"
echo "ok: check-layers passes the tree's copy, names the 3 planted includes and the unlisted folder, refuses no table"

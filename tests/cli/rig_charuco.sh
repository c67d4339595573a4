#!/usr/bin/env bash
# calibrate --camera DIR --camera DIR with a ChArUco board: the views rendered by render_charuco
# (12 views, 3 partly out of the frame) given as two cameras' folders, the second's files
# renamed; the same views in both cameras make a rig of two coincident cameras, so the
# recovered extrinsics must be the identity (partial views pair corner by id) and both
# cameras' fx within 1 % of the renderer's.
# Usage: bash rig_charuco.sh DECAL_BINARY SOURCE_DIR
set -euo pipefail
DECAL=$1
RENDER="$(dirname "$DECAL")/render_charuco"
[ -x "$RENDER" ] || { echo "FAIL: $RENDER not built" >&2; exit 1; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$2/tests/support/cli_checks.sh"
mkdir "$T/a" "$T/b"
truth_fx=$("$RENDER" "$T/a" | awk '$1=="fx"{print $2}')
for f in "$T"/a/view*.png; do n=$(basename "$f"); cp "$f" "$T/b/cam_b_${n#view}"; done
"$DECAL" calibrate --camera "$T/a" --camera "$T/b" --board charuco:10x8 --spacing 30mm --marker 22mm \
  -o "$T/rig.yaml" > "$T/out.txt" || fail "rig calibrate exited $?"
grep -q 'rig.yaml: 2 cameras, 12 frames' "$T/out.txt" || fail "frames: $(cat "$T/out.txt")"
below "baseline" "$(scalar baseline <(sed -n '/^cam1:/,$p' "$T/rig.yaml"))" 1e-3
for c in 0 1; do
  near "cam$c fx" "$(matrix camera_matrix <(sed -n "/^cam$c:/,\$p" "$T/rig.yaml") | head -1)" "$truth_fx" 0.01 rel
done
echo ok

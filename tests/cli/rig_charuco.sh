#!/usr/bin/env bash
# calibrate --camera DIR --camera DIR with a ChArUco board: the views rendered by render_charuco
# (12 views, 3 partly out of the frame) given as two cameras' folders, the second's files
# renamed and re-encoded (the same pixels in other bytes: the same file twice is refused);
# the same views in both cameras make a rig of two coincident cameras, so the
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
/usr/bin/python3 - "$T" <<'PYEOF'
import sys, glob, os, cv2
for f in sorted(glob.glob(sys.argv[1] + '/a/view*.png')):
    out = sys.argv[1] + '/b/cam_b_' + os.path.basename(f)[len('view'):]
    cv2.imwrite(out, cv2.imread(f, cv2.IMREAD_UNCHANGED), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    assert open(out, 'rb').read() != open(f, 'rb').read()
PYEOF
"$DECAL" calibrate --camera "$T/a" --camera "$T/b" --board charuco:10x8 --spacing 30mm --marker 22mm \
  -o "$T/rig.yaml" > "$T/out.txt" || fail "rig calibrate exited $?"
grep -q 'rig.yaml: 2 cameras, 12 frames' "$T/out.txt" || fail "frames: $(cat "$T/out.txt")"
below "baseline" "$(scalar baseline <(sed -n '/^cam1:/,$p' "$T/rig.yaml"))" 1e-3
for c in 0 1; do
  near "cam$c fx" "$(matrix camera_matrix <(sed -n "/^cam$c:/,\$p" "$T/rig.yaml") | head -1)" "$truth_fx" 0.01 rel
done
echo ok

#!/usr/bin/env bash
# --model auto, the default of decal calibrate: a simulated fisheye past 90 degrees gets
# zhang/kannala-brandt with model_selection in the YAML (read by cv::FileStorage), the report and
# the summary; a bowed board gets its bow, --flat-board keeps it flat; --method alone and an
# explicit --model keep the old behaviour (no model_selection); conflicting flags exit 2 with one
# line; batch passes --model auto / --flat-board on and its summary names the chosen model.
# Usage: bash model_auto.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: model_auto.sh DECAL_BINARY SOURCE_DIR}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

FISH=(--board 10x7 --spacing 30mm --image-size 1280x800)
"$DECAL" simulate --lens kannala-brandt --fx 380 --kb -0.03,0.002,0,0 "${FISH[@]}" --images 12 --test-images 0 \
  --max-incidence-deg 110 --partial 0.5 --noise 0.2 --seed 3 --out "$T/fish" > /dev/null || fail "simulate fisheye"
"$DECAL" calibrate --corners "$T/fish/corners.vnl" "${FISH[@]}" -o "$T/fish.yaml" --report "$T/fish.json" \
  > "$T/fish.txt" 2> "$T/fish.err" || fail "default calibrate on the fisheye: exit $? $(cat "$T/fish.err")"
grep -Eq '^model auto: zhang/kannala-brandt [0-9.]+ px' "$T/fish.txt" || fail "summary: $(cat "$T/fish.txt")"
/usr/bin/python3 - "$T" <<'PY' || fail "fisheye YAML / report"
import sys, json, cv2
t = sys.argv[1]
fs = cv2.FileStorage(t + '/fish.yaml', cv2.FILE_STORAGE_READ)
assert fs.getNode('method').string() == 'zhang', fs.getNode('method').string()
assert fs.getNode('distortion_model').string() == 'kannala-brandt'
m = fs.getNode('model_selection')
assert m.isMap()
assert m.getNode('chosen').string() == 'zhang/kannala-brandt'
assert 0 < m.getNode('chosen_score').real() < 0.3, m.getNode('chosen_score').real()
assert m.getNode('criterion').string().startswith('held-out RMS')
assert m.getNode('board_warp_rule').string() == 'held-out error'
assert int(m.getNode('board_warp_estimated').real()) in (0, 1)
r = json.load(open(t + '/fish.json'))['model_selection']
assert r['chosen'] == 'zhang/kannala-brandt' and abs(r['chosen_score'] - m.getNode('chosen_score').real()) < 1e-12
if r['runner_up'] is not None:
    assert r['runner_up'] == m.getNode('runner_up').string() and r['runner_up'] != r['chosen']
    assert not r['runner_up_score_is_bound'] and r['runner_up_score'] >= r['chosen_score'] * 0.99
print('fisheye: %s %.4f px, runner-up %s %s, skipped %s' % (r['chosen'], r['chosen_score'], r['runner_up'],
      r['runner_up_score'], r['skipped']))
PY

# The bow: estimated on a bowed board, not with --flat-board; --method alone: as before (flat, no model_selection).
B=(--board 11x15 --spacing 19.8mm --image-size 640x480)
"$DECAL" simulate --lens stereographic --fx 300 "${B[@]}" --images 15 --test-images 0 --noise 0.1 --seed 2 \
  --board-warp 0.3,-0.5 --out "$T/bow" > /dev/null || fail "simulate bowed"
C=(--quiet --corners "$T/bow/corners.vnl" "${B[@]}")
"$DECAL" calibrate "${C[@]}" -o "$T/bow.yaml" || fail "default calibrate on the bowed board"
"$DECAL" calibrate "${C[@]}" --flat-board -o "$T/flat.yaml" || fail "--flat-board"
"$DECAL" calibrate "${C[@]}" --model auto --board-warp -o "$T/forced.yaml" || fail "--model auto --board-warp"
"$DECAL" calibrate "${C[@]}" --method decoupled -o "$T/old.yaml" || fail "--method decoupled"
"$DECAL" calibrate "${C[@]}" --model division -o "$T/div.yaml" || fail "--model division"
/usr/bin/python3 - "$T" <<'PY' || fail "bow keys"
import sys, cv2
t = sys.argv[1]
files = {}
def node(f, k):
    if f not in files: files[f] = cv2.FileStorage(t + '/' + f, cv2.FILE_STORAGE_READ)
    return files[f].getNode(k)
w = node('bow.yaml', 'board_warp').mat().ravel()
assert abs(w[0] - 0.3) < 0.05 and abs(w[1] + 0.5) < 0.05, w
m = node('bow.yaml', 'model_selection')
assert int(m.getNode('board_warp_estimated').real()) == 1
assert m.getNode('bowed_score').real() < m.getNode('flat_score').real()
assert node('flat.yaml', 'board_warp').empty()
assert int(node('flat.yaml', 'model_selection').getNode('board_warp_estimated').real()) == 0
assert node('flat.yaml', 'model_selection').getNode('board_warp_rule').string() == '--flat-board'
assert not node('forced.yaml', 'board_warp').empty()
assert node('forced.yaml', 'model_selection').getNode('board_warp_rule').string() == '--board-warp'
for f in ('old.yaml', 'div.yaml'):
    assert node(f, 'model_selection').empty(), f
    assert node(f, 'board_warp').empty(), f
    assert node(f, 'method').string() == 'decoupled'
print('bow: estimated %.3f %.3f (truth 0.3 -0.5); --flat-board flat; --method / --model: no selection' % (w[0], w[1]))
PY

# Conflicting flags: exit 2, one line, no output.
expect2() {
  local name=$1 pattern=$2
  shift 2
  "$DECAL" calibrate "${C[@]}" -o "$T/x.yaml" "$@" 2> "$T/err.txt"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] && grep -q -- "$pattern" "$T/err.txt" || fail "$name: $(cat "$T/err.txt")"
  [ ! -e "$T/x.yaml" ] || fail "$name: an output was written"
}
expect2 "--model auto --method zhang" "give --model auto or --method" --model auto --method zhang
expect2 "--board-warp --flat-board" "give --board-warp or --flat-board" --board-warp --flat-board
expect2 "--model auto --no-refine --board-warp" "--no-refine" --no-refine --board-warp

# batch: the flags go through, summary.csv names the chosen model.
mkdir -p "$T/sets/fish" && cp "$T/fish/corners.vnl" "$T/sets/fish/"
"$DECAL" batch --quiet --jobs 1 --out-dir "$T/b1" "${FISH[@]}" --model auto --flat-board "$T/sets/fish" ||
  fail "batch --model auto --flat-board"
col=$(head -1 "$T/b1/summary.csv" | tr ',' '\n' | grep -nx model | cut -d: -f1)
[ "$(sed -n 2p "$T/b1/summary.csv" | cut -d, -f"$col")" = kannala-brandt ] ||
  fail "summary.csv model: $(cat "$T/b1/summary.csv")"
grep -q 'board_warp_rule: "--flat-board"' "$T/b1/fish.yaml" || fail "batch did not pass --flat-board"
echo "model_auto: ok"

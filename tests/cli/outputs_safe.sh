#!/usr/bin/env bash
# Outputs never destroy anything: a FIFO, a device or a directory given as output is refused
# (exit 2) and left as it was; an output that is an input (same path, hard or symbolic
# link) or another output is refused before any work; a failing output leaves the others
# unwritten (all or none), also in simulate; a 255-byte name works; SIGTERM leaves no temp
# file; a stdout that cannot be written is exit 2.
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$T"
F=(--board 11x8 --spacing 20mm --image-size 640x480)
"$DECAL" simulate --lens stereographic --fx 400 "${F[@]}" --noise 0.1 --images 8 --test-images 2 --out sim
CAL=("$DECAL" calibrate --quiet --method zhang --corners sim/corners.vnl "${F[@]}")
cp sim/corners.vnl keep.vnl

# expect_refused WHAT PATTERN CMD...: exit 2, one line containing PATTERN
expect_refused() {
  local what=$1 pattern=$2
  shift 2
  local rc=0
  timeout 120 "$@" >out.txt 2>err.txt || rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat err.txt))"
  grep -q -- "$pattern" err.txt || fail "$what: message '$(cat err.txt)' lacks '$pattern'"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$what: more than one line: $(cat err.txt)"
}
# unchanged: sim/corners.vnl is still the simulated file
unchanged() { cmp -s sim/corners.vnl keep.vnl || fail "$1: the input sim/corners.vnl was changed"; }

# ---- special files
mkfifo f.yaml
expect_refused "-o FIFO" "refusing to replace a FIFO" "${CAL[@]}" -o f.yaml
[ -p f.yaml ] || fail "the FIFO was replaced"
mkdir d.yaml
expect_refused "-o directory" "refusing to replace a directory" "${CAL[@]}" -o d.yaml
ln -s /dev/null null.yaml
expect_refused "-o link to /dev/null" "a character device" "${CAL[@]}" -o null.yaml
[ -c /dev/null ] || fail "/dev/null is no longer a device"
if mknod dev.yaml c 1 3 2>/dev/null; then  # as root: a device node of our own
  expect_refused "-o device" "refusing to replace a character device" "${CAL[@]}" -o dev.yaml
  [ -c dev.yaml ] || fail "the device node was replaced"
fi

# ---- outputs that are inputs, or each other
expect_refused "-o = --corners" "refusing to overwrite the input --corners" "${CAL[@]}" -o sim/corners.vnl
unchanged "-o = --corners"
expect_refused "--cameramodel = --corners" "refusing to overwrite the input" "${CAL[@]}" -o g.yaml \
  --cameramodel ./sim/../sim/corners.vnl
unchanged "--cameramodel = --corners"
ln sim/corners.vnl hard.yaml
expect_refused "-o hard link of --corners" "refusing to overwrite the input" "${CAL[@]}" -o hard.yaml
ln -s sim/corners.vnl soft.yaml
expect_refused "-o symlink to --corners" "refusing to overwrite the input" "${CAL[@]}" -o soft.yaml
unchanged "links"
expect_refused "--test-corners = --report" "refusing to overwrite the input --test-corners" "${CAL[@]}" -o g.yaml \
  --test-corners sim/test-corners.vnl --report sim/test-corners.vnl
expect_refused "correct -o = --corners" "refusing to overwrite the input --corners" \
  "$DECAL" correct --quiet --corners sim/corners.vnl "${F[@]}" -o sim/corners.vnl
unchanged "correct"
{ printf 'P5\n64 48\n255\n'; head -c 3072 /dev/zero; } > blank.pgm
cp blank.pgm blank0.pgm
expect_refused "detect -o IMAGE" "refusing to overwrite the input IMAGE" \
  "$DECAL" detect --quiet --board 11x8 --spacing 20mm blank.pgm -o blank.pgm
cmp -s blank.pgm blank0.pgm || fail "detect overwrote its image"
expect_refused "--report = -o" "--report: the same file as -o" "${CAL[@]}" -o g.yaml --report ./g.yaml

# ---- all or none
echo "old yaml" > g.yaml
expect_refused "--report in a missing folder" "--report: cannot write: folder /nonexistent" \
  "${CAL[@]}" -o g.yaml --report /nonexistent/r.json
grep -qx "old yaml" g.yaml || fail "g.yaml replaced although --report failed"
"${CAL[@]}" -o g.yaml --cameramodel g.cameramodel --report g.json --plots plots || fail "a good run failed"
grep -q '^camera_matrix' g.yaml && [ -s g.cameramodel ] && [ -s g.json ] && [ -s plots/residuals.png ] \
  || fail "a good run did not write every output"
# simulate: a truth.yaml that cannot be written leaves the old corners.vnl in place
cp -r sim sim2
cp sim2/corners.vnl sim2-corners.old
rm sim2/truth.yaml && mkdir sim2/truth.yaml
expect_refused "simulate, truth.yaml a directory" "truth.yaml: refusing to replace a directory" \
  "$DECAL" simulate --lens equidistant --fx 300 "${F[@]}" --images 4 --seed 5 --out sim2
cmp -s sim2/corners.vnl sim2-corners.old || fail "simulate replaced corners.vnl without its truth.yaml"
expect_refused "simulate into a missing folder" "cannot create" \
  "$DECAL" simulate --lens equidistant --fx 300 "${F[@]}" --out f.yaml/x

# ---- names and temp files
long=$(printf 'n%.0s' $(seq 250)).yaml  # 255 bytes, the longest legal name
"${CAL[@]}" -o "$long" || fail "a 255-byte output name failed"
[ -s "$long" ] || fail "no output under the 255-byte name"
# SIGTERM at moments across the run (the later ones during the outputs): no temp file stays
start=$(date +%s.%N)
"${CAL[@]}" -o t.yaml --report t.json --plots tplots
full=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.3f", b-a}')
for frac in 0.6 0.9 0.98; do
  mkdir "k$frac"
  "${CAL[@]}" -o "k$frac/t.yaml" --report "k$frac/t.json" --plots "k$frac/plots" &
  pid=$!
  sleep "$(awk -v a="$full" -v f="$frac" 'BEGIN{printf "%.3f", a*f}')"
  kill -TERM "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  left=$(find "k$frac" -name '.decal-*' -o -name '*.tmp.*')
  [ -z "$left" ] || fail "SIGTERM at $frac left temp files: $left"
done
[ -z "$(find . -name '.decal-*' -o -name '*.tmp.*')" ] || fail "temp files left: $(find . -name '.decal-*')"

# ---- stdout
if [ -w /dev/full ]; then
  expect_refused "map > /dev/full" "stdout: cannot write" sh -c "echo 300 200 | '$DECAL' map --calib g.yaml --undistort >/dev/full"
  expect_refused "locate-line > /dev/full" "stdout: cannot write" sh -c "'$DECAL' locate-line --calib g.yaml \
    --camera-from-world 0,0,0,0,0,1000 --world 0,0 250,0 --pixels 300,300 400,300 >/dev/full"
fi
echo "outputs_safe.sh: ok"

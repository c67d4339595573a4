#!/bin/bash
# decal simulate with the wide-lens flags: a kannala-brandt lens with tangential decentring, a
# field stop and partial views writes '- - -' rows for its missing corners, the same flags give
# the same files, and bad values of the new flags exit 2 with one message and no output.
# usage: simulate_wide.sh DECAL_BINARY SOURCE_DIR
set -u
decal=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmd=(simulate --lens kannala-brandt --fx 380 --kb -0.03,0.002,0,0 --tangential 5e-4,-2e-4
     --image-size 1280x800 --board 10x7 --spacing 30mm --images 10 --test-images 2
     --max-incidence-deg 110 --partial 0.5 --noise 0.2)
"$decal" "${cmd[@]}" --out "$tmp/a" || fail "first run exit $?"
"$decal" "${cmd[@]}" --out "$tmp/b" || fail "second run exit $?"
for f in corners.vnl test-corners.vnl truth.yaml; do
  cmp -s "$tmp/a/$f" "$tmp/b/$f" || fail "$f differs between two runs"
done
[ "$(grep -vc '^#' "$tmp/a/corners.vnl")" = 700 ] || fail "corners.vnl row count"
missing=$(awk '$2 == "-" {print $1}' "$tmp/a/corners.vnl" | sort -u | wc -l)
[ "$missing" -ge 5 ] || fail "only $missing training views have missing corners"
grep -q '^lens: kannala-brandt' "$tmp/a/truth.yaml" || fail "truth.yaml lens"
grep -q '^kb_coefficients:' "$tmp/a/truth.yaml" || fail "truth.yaml has no kb_coefficients"
grep -q '^tangential:' "$tmp/a/truth.yaml" || fail "truth.yaml has no tangential"
grep -q 'present:' "$tmp/a/truth.yaml" || fail "truth.yaml has no present mask"
"$decal" simulate --lens double-sphere --ds -0.18,0.59 --fx 350 --image-size 1280x800 --board 10x7 \
  --spacing 30mm --images 4 --test-images 0 --out "$tmp/ds" || fail "double-sphere exit $?"
grep -q '^double_sphere:' "$tmp/ds/truth.yaml" || fail "truth.yaml has no double_sphere"

base=(--lens kannala-brandt --fx 380 --image-size 1280x800 --board 10x7 --spacing 30mm)
n=0
while read -r extra; do
  n=$((n + 1))
  # shellcheck disable=SC2086
  "$decal" simulate "${base[@]}" $extra --out "$tmp/bad$n" 2>"$tmp/err"
  rc=$?
  [ $rc = 2 ] || fail "'$extra' exit $rc, expected 2"
  [ "$(wc -l <"$tmp/err")" = 1 ] && grep -q '^decal: ' "$tmp/err" || fail "'$extra' message: $(cat "$tmp/err")"
  [ -e "$tmp/bad$n" ] && fail "'$extra' created output"
done <<'LIST'
--kb 1,2,3
--kb -10,0,0,0
--ds 0,0.5
--distortion-center 600,400
--tangential 0.5,0
--max-incidence-deg 0
--max-incidence-deg 200
--partial 1.5
--partial -0.1
LIST
"$decal" simulate --lens stereographic --kb 0,0,0,0 --fx 300 --image-size 640x480 --board 10x7 \
  --spacing 30mm --out "$tmp/bad-st" 2>/dev/null && fail "--kb accepted with a stereographic lens"
"$decal" simulate --lens double-sphere --fx 300 --image-size 640x480 --board 10x7 \
  --spacing 30mm --out "$tmp/bad-ds" 2>/dev/null && fail "double-sphere accepted without --ds"
[ $n = 9 ] || fail "ran $n bad cases"
exit 0

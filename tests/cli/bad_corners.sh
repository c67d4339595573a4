#!/usr/bin/env bash
# End-to-end: `decal calibrate` on malformed corner files exits 2, prints exactly one line
# "decal: FILE:LINE: ..." on stderr, and leaves no output file.
# Usage: bash bad_corners.sh DECAL_BINARY SOURCE_DIR
set -u
DECAL=${1:?usage: bad_corners.sh DECAL_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# A valid 9x6 block of 54 rows for image $1 (a slightly distorted grid).
block() {
  local name=$1 r c
  for r in 0 1 2 3 4 5; do
    for c in 0 1 2 3 4 5 6 7 8; do
      printf '%s %s %s 0\n' "$name" "$((100 + 40 * c + r)).25" "$((80 + 45 * r + c)).5"
    done
  done
}
legend='# filename x y level'

# name | expected line | file content (built below)
make_case() {  # $1 = case name, $2 = expected line; content on stdin
  cat >"$TMP/$1.vnl"
  echo "$1 $2" >>"$TMP/cases"
}

printf '' | make_case empty 1
{ echo '# filename x y'; block a.png; } | make_case wrong_legend 1
{ block a.png; } | make_case no_legend 1
{ echo "$legend"; block a.png; block b.png | sed '10s/ 0$/ 0 7/'; block c.png; } | make_case five_columns 65
{ echo "$legend"; block a.png | sed '3s/^a.png [^ ]*/a.png abc/'; block b.png; block c.png; } | make_case not_a_number 4
{ echo "$legend"; block a.png | sed '20s/^a.png [^ ]*/a.png nan/'; block b.png; block c.png; } | make_case nan 21
{ echo "$legend"; block a.png | sed '7s/^\(a.png [^ ]*\) [^ ]*/\1 -/'; block b.png; block c.png; } | make_case y_dash 8
{ echo "$legend"; block a.png | sed '5s/ 0$/ 1.5/'; block b.png; block c.png; } | make_case level_fraction 6
{ echo "$legend"; block a.png | head -40; block b.png; block c.png; } | make_case mid_block 42
{ echo "$legend"; block a.png; block b.png; block c.png | head -30; } | make_case ends_mid_block 139
{ echo "$legend"; block a.png; block b.png; block a.png; } | make_case twice 110
{ echo "$legend"; block a.png; block b.png; } | make_case too_few_images 109
{ echo "$legend"; block a.png; block b.png | awk 'NR>3{$2="-";$3="-";$4="-"}1'; block c.png; } | make_case three_corners 56
{ echo "$legend"; block a.png; block b.png; block c.png; } | sed 's/$/\r/; 100s/ 0\r$/ x\r/' | make_case crlf_level 100
{ echo "$legend"; block a.png; block b.png | sed '8s/^b.png [^ ]*/b.png 700.5/'; block c.png; } | make_case off_image 63
{ echo "$legend"; block a.png; block b.png | awk 'NR>9{$2="-";$3="-";$4="-"}1'; block c.png; } | make_case one_row 56
{ echo "$legend"; block a.png; block b.png | sed "5s/ 0\$/ $(head -c 9000 /dev/zero | tr '\0' 1)/"; block c.png; } | make_case long_line 60

fail=0
ran=0
while read -r name line; do
  bad="$TMP/$name.vnl"
  out="$TMP/$name.out.yaml"
  "$DECAL" calibrate --method zhang --model poly-r2 --corners "$bad" --board 9x6 --spacing 25mm \
    --image-size 640x480 -o "$out" >"$TMP/stdout" 2>"$TMP/stderr"
  code=$?
  ran=$((ran + 1))
  nlines=$(wc -l <"$TMP/stderr")
  first=$(head -n1 "$TMP/stderr")
  problems=""
  [ "$code" -eq 2 ] || problems+=" exit=$code(want 2)"
  [ "$nlines" -eq 1 ] || problems+=" stderr-lines=$nlines(want 1)"
  case "$first" in
    "decal: $bad:$line: "*) ;;
    *) problems+=" stderr-prefix(want 'decal: $bad:$line: ')" ;;
  esac
  [ ! -e "$out" ] || problems+=" output-file-exists"
  ls "$TMP" | grep -q "^$name.out.yaml.tmp" && problems+=" temp-file-left"
  if [ -n "$problems" ]; then
    echo "FAIL $name:$problems"
    echo "  stderr: $(cat "$TMP/stderr")"
    fail=$((fail + 1))
  else
    echo "ok   $name: $first"
  fi
done <"$TMP/cases"

echo "$ran cases, $fail failed"
[ "$ran" -ge 10 ] && [ "$fail" -eq 0 ]

#!/usr/bin/env bash
# Checks every #include "..." of the checked folders against the layer table, the markdown
# table under "## Layers" in docs/architecture.md (columns | folder | holds | may include |):
# a file may include its own folder's headers and those of the folders its row names.
# In "may include", `F*` is folder F and every folder under it, `*` everything; a folder
# without a row may be neither included from nor include anything.
# Prints each violation as "FILE:LINE: includes X, which FOLDER may not include" and exits 1
# if there is any, 2 when the table cannot be read.
#   usage: scripts/check-layers.sh [ROOT]   (ROOT: the source tree, default this script's)
set -euo pipefail
ROOT=${1:-$(dirname "$0")/..}
cd "$ROOT"
DOC=docs/architecture.md
CHECKED=(core tool validate splined imageio fuzz bench)

[ -f "$DOC" ] || { echo "check-layers: $DOC: missing" >&2; exit 2; }
# "FOLDER<TAB>ALLOWED ..." per row: the backticked names of the first and third columns.
table=$(awk '
  /^## / { in_layers = ($0 == "## Layers"); next }
  in_layers && /^\|/ {
    n = split($0, col, "|")
    if (n < 5 || col[2] ~ /^ *folder *$/ || col[2] ~ /^[ -]*$/) next
    if (!match(col[2], /`[^`]+`/)) next
    folder = substr(col[2], RSTART + 1, RLENGTH - 2)
    allowed = ""
    rest = col[4]
    while (match(rest, /`[^`]+`/)) {
      allowed = allowed " " substr(rest, RSTART + 1, RLENGTH - 2)
      rest = substr(rest, RSTART + RLENGTH)
    }
    print folder "\t" allowed
  }' "$DOC")
[ -n "$table" ] || { echo "check-layers: $DOC: no table under '## Layers'" >&2; exit 2; }

set -f  # the table's `core/*` and `*` are patterns, not file names
declare -A may
while IFS=$'\t' read -r folder allowed; do may[$folder]=$allowed; done <<<"$table"

# Whether a file of `from` may include a header of folder `to`.
allowed() {
  local from=$1 to=$2 a
  [ "$from" = "$to" ] && return 0
  for a in ${may[$from]}; do
    case $a in
      '*') return 0 ;;
      *'*') [[ $to == "${a%\*}"* ]] && return 0 ;;
      *) [ "$a" = "$to" ] && return 0 ;;
    esac
  done
  return 1
}

violations=0
while IFS= read -r file; do
  from=$(dirname "$file")/
  if [ -z "${may[$from]+set}" ]; then
    echo "$file:1: is in $from, which has no row in the layer table ($DOC)"
    violations=$((violations + 1))
    continue
  fi
  while IFS=: read -r line text; do
    inc=${text#*\"}
    inc=${inc%%\"*}
    case $inc in
      */*) to=$(dirname "$inc")/ ;;
      *) to=$from ;;  # beside the including file
    esac
    if ! allowed "$from" "$to"; then
      echo "$file:$line: includes $inc, which $from may not include"
      violations=$((violations + 1))
    fi
  done < <(grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$file" || true)
done < <(find "${CHECKED[@]}" -type f \( -name '*.h' -o -name '*.cc' \) 2>/dev/null | LC_ALL=C sort)

if [ "$violations" -gt 0 ]; then
  echo "check-layers: $violations include(s) against the layer table in $DOC"
  exit 1
fi
echo "check-layers: every include of ${CHECKED[*]} follows the layer table in $DOC"

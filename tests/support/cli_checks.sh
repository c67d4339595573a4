# Checks shared by the CLI tests (tests/cli/*.sh source this file): read numbers from the YAML
# decal writes and fail with one line naming what was expected.
fail() { echo "FAIL: $*" >&2; exit 1; }
matrix() {  # KEY FILE -> the numbers of the matrix's data, one a line
  awk -v key="$1:" '
    $1 == key { inside = 1; next }
    inside && /data:/ { sub(/.*\[/, ""); grab = 1 }
    grab { line = $0; sub(/\].*/, "", line); gsub(/,/, " ", line); n = split(line, a, " ");
           for (i = 1; i <= n; i++) print a[i]; if ($0 ~ /\]/) exit }' "$2"
}
scalar() { awk -v key="$1:" '$1 == key { print $2; exit }' "$2"; }  # KEY FILE -> its number
near() {  # NAME GOT WANT TOL [rel]: |GOT - WANT| <= TOL (relative to |WANT| with "rel")
  awk -v g="$2" -v w="$3" -v t="$4" -v rel="${5:-}" 'BEGIN {
    d = g - w; if (d < 0) d = -d; lim = (rel == "rel") ? t * (w < 0 ? -w : w) : t; exit !(d <= lim) }' ||
    fail "$1 = $2, expected $3 +- $4 ${5:-}"
}
below() { awk -v g="$2" -v t="$3" 'BEGIN { exit !(g < t) }' || fail "$1 = $2, expected below $3"; }

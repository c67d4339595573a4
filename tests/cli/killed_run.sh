#!/usr/bin/env bash
# A decal calibrate killed with SIGKILL at any moment leaves nothing under the output
# names: no OUT.yaml (or, when OUT.yaml existed before, the old file unchanged), no report,
# no half-written plot. Only a hidden temp ".decal-XXXXXX" may remain, never a partial file under NAME.
set -euo pipefail
DECAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
BOARD=(--board 11x15 --spacing 20mm)
SIZE=(--image-size 1280x960)
"$DECAL" simulate --lens equidistant --fx 700 "${SIZE[@]}" "${BOARD[@]}" --images 20 --test-images 0 \
  --noise 0.3 --seed 9 --out "$T/cam"
# zhang: the faster method under the sanitizers; the outputs are written the same way
CAL=("$DECAL" calibrate --quiet --method zhang --corners "$T/cam/corners.vnl" "${BOARD[@]}" "${SIZE[@]}")
# the full run's time, to kill at fractions of it
start=$(date +%s.%N)
"${CAL[@]}" -o "$T/full.yaml" --report "$T/full.json" --plots "$T/full-plots"
full=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.3f", b-a}')
[ -s "$T/full.yaml" ] || fail "the full run wrote no YAML"
echo "killed_run.sh: full run ${full} s" >&2
for frac in 0.1 0.5 0.9 0.97; do
  d="$T/k$frac"
  mkdir -p "$d"
  echo "old content" > "$d/old.yaml"
  "${CAL[@]}" -o "$d/out.yaml" --report "$d/out.json" --plots "$d/plots" &
  pid=$!
  "${CAL[@]}" -o "$d/old.yaml" &
  pid2=$!
  sleep "$(awk -v a="$full" -v f="$frac" 'BEGIN{printf "%.3f", a*f}')"
  kill -9 "$pid" "$pid2" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  wait "$pid2" 2>/dev/null || true
  # out.yaml: absent, or complete (the run finished before the kill)
  if [ -e "$d/out.yaml" ]; then
    cmp -s <(grep -v '^calibration_time:' "$d/out.yaml") <(grep -v '^calibration_time:' "$T/full.yaml") \
      || fail "kill at $frac: out.yaml exists and differs from a complete run"
  fi
  if [ -e "$d/out.json" ]; then
    /usr/bin/python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$d/out.json" \
      || fail "kill at $frac: partial report"
  fi
  if [ -d "$d/plots" ]; then
    for p in "$d"/plots/*.png; do
      [ -e "$p" ] || continue
      /usr/bin/python3 -c "import cv2,sys; sys.exit(0 if cv2.imread(sys.argv[1]) is not None else 1)" "$p" \
        || fail "kill at $frac: partial plot $p"
    done
  fi
  # old.yaml: the old content or a complete new calibration, nothing in between
  if ! grep -qx 'old content' "$d/old.yaml"; then
    cmp -s <(grep -v '^calibration_time:' "$d/old.yaml") <(grep -v '^calibration_time:' "$T/full.yaml") \
      || fail "kill at $frac: old.yaml replaced by something incomplete"
  fi
  # nothing else under a final name
  for f in "$d"/*; do
    case "$(basename "$f")" in
      out.yaml|out.json|old.yaml|plots|*.tmp.*) ;;
      *) fail "kill at $frac: unexpected file $f" ;;
    esac
  done
done
echo "killed_run.sh: ok"

#!/usr/bin/env bash
# decal validate with an mrcal that never answers (a fake mrcal-calibrate-cameras that sleeps):
#  - --mrcal-timeout 1 stops it: exit 2 with one line naming the timeout, mrcal's process gone,
#    the temporary directory removed;
#  - SIGTERM / SIGINT of validate: mrcal stopped, the temporary directory removed, validate ends
#    by the signal.
set -uo pipefail
DECAL=$(realpath "$1")
T=$(mktemp -d)
VPID=
cleanup() {
  [ -n "$VPID" ] && kill -KILL "$VPID" 2>/dev/null
  [ -s "$T/fake.pid" ] && kill -KILL "$(cat "$T/fake.pid")" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
wait_for() { for _ in $(seq 200); do eval "$1" && return 0; sleep 0.05; done; return 1; }
BOARD=(--board 8x6 --spacing 20mm --image-size 800x600)
"$DECAL" simulate --lens stereographic --fx 320 "${BOARD[@]}" --images 6 --test-images 0 --noise 0.2 --out "$T/sim" \
  > /dev/null || fail simulate
"$DECAL" calibrate --corners "$T/sim/corners.vnl" "${BOARD[@]}" -o "$T/cal.yaml" --quiet || fail calibrate
cat > "$T/fake-mrcal" <<'PY'
import os, time
with open(os.environ["FAKE_PID"], "w") as f:
    f.write(str(os.getpid()))
time.sleep(120)
PY
mkdir "$T/tmp"
export TMPDIR="$T/tmp" DECAL_MRCAL_CALIBRATE="$T/fake-mrcal" FAKE_PID="$T/fake.pid"
VALIDATE=("$DECAL" validate --calib "$T/cal.yaml" --corners "$T/sim/corners.vnl" "${BOARD[@]}"
          --lensmodel LENSMODEL_OPENCV8)
fake_gone() { ! kill -0 "$(cat "$T/fake.pid")" 2>/dev/null; }

# --- --mrcal-timeout
start=$(date +%s.%N)
"${VALIDATE[@]}" --mrcal-timeout 1 > /dev/null 2> "$T/err.txt"
rc=$?
took=$(echo "$(date +%s.%N) - $start" | bc)
[ $rc -eq 2 ] || fail "timeout: exit $rc: $(cat "$T/err.txt")"
[ "$(wc -l < "$T/err.txt")" -eq 1 ] && grep -q -- "--mrcal-timeout" "$T/err.txt" || fail "timeout message: $(cat "$T/err.txt")"
[ "$(echo "$took < 6" | bc)" -eq 1 ] || fail "timeout: took $took s"
[ -s "$T/fake.pid" ] || fail "the fake mrcal did not run"
wait_for fake_gone || fail "timeout: mrcal still runs"
[ -z "$(ls -A "$T/tmp")" ] || fail "timeout: temporary directory left: $(ls -A "$T/tmp")"
"${VALIDATE[@]}" --mrcal-timeout -1 > /dev/null 2>&1
[ $? -eq 2 ] || fail "--mrcal-timeout -1 accepted"

# --- SIGTERM, SIGINT (job control: a background job would ignore SIGINT)
for sig in TERM INT; do
  rm -f "$T/fake.pid"
  set -m
  "${VALIDATE[@]}" > /dev/null 2>&1 &
  VPID=$!
  set +m
  wait_for '[ -s "$T/fake.pid" ]' || fail "$sig: the fake mrcal did not start"
  kill -s $sig "$VPID"
  wait "$VPID"
  rc=$?
  VPID=
  want=$((128 + $(kill -l $sig)))
  [ $rc -eq $want ] || fail "SIG$sig: exit $rc, expected $want (ended by the signal)"
  wait_for fake_gone || fail "SIG$sig: mrcal still runs"
  [ -z "$(ls -A "$T/tmp")" ] || fail "SIG$sig: temporary directory left: $(ls -A "$T/tmp")"
done
echo "validate_signals.sh: ok"

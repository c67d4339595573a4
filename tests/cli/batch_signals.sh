#!/usr/bin/env bash
# decal batch under signals, hangs and odd data set names. A hung camera is a FIFO as
# corners.vnl: its calibrate blocks opening it until someone writes.
#  - names: '/' and '//' (used to loop forever), '' and names with a newline or a tab are refused
#    with exit 2 and one line; '.' and 'cam/sub/..' are named after the directory they are; '?' is
#    an ordinary character;
#  - --timeout: the hung camera is stopped (status timeout), the others are calibrated;
#  - SIGTERM / SIGHUP / SIGINT: forwarded to the running cameras, which are waited for; the summary holds
#    what finished and 'interrupted' for the rest; batch ends by the signal; no temporary file;
#  - SIGKILL: the cameras do not outlive batch.
set -uo pipefail
DECAL=$(realpath "$1")
T=$(mktemp -d)
BATCH_PID=
cleanup() {
  [ -n "$BATCH_PID" ] && kill -KILL "$BATCH_PID" 2>/dev/null
  # unblock any calibrate still opening a FIFO (it then reads an empty file and stops)
  for f in "$T"/sets/hung*/corners.vnl; do [ -p "$f" ] && timeout 1 bash -c "echo > '$f'" 2>/dev/null; done
  rm -rf "$T"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
wait_for() { for _ in $(seq 200); do eval "$1" && return 0; sleep 0.05; done; return 1; }
# calibrate processes still reading one of our hung data sets
hung_count() { pgrep -f -- "calibrate --corners $T/sets/hung" | wc -l; }
hung_left() { [ "$(hung_count)" -gt 0 ]; }
BOARD=(--board 8x6 --spacing 20mm --image-size 800x600)
for s in 1 2; do
  "$DECAL" simulate --lens stereographic --fx 320 "${BOARD[@]}" --images 6 --test-images 0 --noise 0.2 --seed $s \
    --out "$T/sets/cam$s" > /dev/null || fail "simulate"
done
for h in hung1 hung2; do mkdir -p "$T/sets/$h" && mkfifo "$T/sets/$h/corners.vnl"; done

# --- names
for d in / //; do
  timeout 10 "$DECAL" batch --out-dir "$T/n" "${BOARD[@]}" "$d" > /dev/null 2> "$T/err.txt"
  rc=$?
  [ $rc -eq 2 ] || fail "data set '$d': exit $rc (124: it loops)"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "data set '$d': $(cat "$T/err.txt")"
done
mkdir -p "$T/sets/a
b" "$T/sets/a	b"
for d in "" "$T/sets/a
b" "$T/sets/a	b"; do
  "$DECAL" batch --out-dir "$T/n" "${BOARD[@]}" "$T/sets/cam1" "$d" > /dev/null 2> "$T/err.txt"
  rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "data set '$d': exit $rc, $(cat "$T/err.txt")"
done
[ ! -e "$T/n/cam1.yaml" ] || fail "a refused name must stop the batch before anything runs"
mkdir -p "$T/sets/cam2/sub"
(cd "$T/sets/cam1" && "$DECAL" batch --out-dir "$T/n" "${BOARD[@]}" . "$T/sets/cam2/sub/..") > /dev/null 2> "$T/err.txt" ||
  fail "'.' and 'cam2/sub/..': $(cat "$T/err.txt")"
[ -s "$T/n/cam1.yaml" ] && [ -s "$T/n/cam2.yaml" ] || fail "'.' and 'cam2/sub/..' not named cam1, cam2: $(ls -A "$T/n")"
[ ! -e "$T/n/.yaml" ] || fail "hidden .yaml written"
# '?' is an ordinary character of a name and of the output directory (the summary's numbers
# used to be empty: OpenCV reads what follows '?' in a file name as options)
cp -r "$T/sets/cam1" "$T/sets/c?m"
"$DECAL" batch --out-dir "$T/o?t" "${BOARD[@]}" "$T/sets/c?m" > /dev/null 2> "$T/err.txt" || fail "'c?m': $(cat "$T/err.txt")"
grep -q '^c?m,ok,0,0\.[0-9]*,' "$T/o?t/summary.csv" || fail "'c?m' has no numbers: $(cat "$T/o?t/summary.csv")"

# --- --timeout: the hung camera is stopped, the other calibrated
start=$(date +%s.%N)
# (--method decoupled: one solve, well inside the timeout under the sanitizers too; the default
# screens several models first)
"$DECAL" batch --jobs 2 --timeout 4 --method decoupled --out-dir "$T/t" "${BOARD[@]}" "$T/sets/cam1" "$T/sets/hung1" \
  > "$T/out.txt" 2> "$T/err.txt"
rc=$?
took=$(echo "$(date +%s.%N) - $start" | bc)
[ $rc -eq 1 ] || fail "timeout: exit $rc"
[ "$(echo "$took < 8" | bc)" -eq 1 ] || fail "timeout: took $took s"
[ "$(sed -n 2p "$T/t/summary.csv" | cut -d, -f1-3)" = "cam1,ok,0" ] || fail "timeout: $(cat "$T/t/summary.csv")"
sed -n 3p "$T/t/summary.csv" | grep -q '^hung1,timeout,' || fail "timeout row: $(sed -n 3p "$T/t/summary.csv")"
grep -q "hung1: timeout" "$T/err.txt" || fail "timeout not reported: $(cat "$T/err.txt")"
wait_for '! hung_left' || fail "timeout: the hung calibrate still runs"

# --- SIGTERM: cam1 done, hung1 and hung2 running, cam2 never started
run_and_signal() {  # SIGNAL OUT
  "$DECAL" batch --jobs 2 --out-dir "$T/$2" "${BOARD[@]}" "$T/sets/cam1" "$T/sets/hung1" "$T/sets/hung2" "$T/sets/cam2" \
    > "$T/$2.out" 2> "$T/$2.err" &
  BATCH_PID=$!
  wait_for "[ -e '$T/$2/cam1.log' ] && [ \$(hung_count) -eq 2 ]" || fail "$1: cameras did not start"
  kill -s "$1" "$BATCH_PID"
  wait "$BATCH_PID"
  rc=$?
  BATCH_PID=
}
check_interrupted() {  # SIGNAL OUT RC
  local csv="$T/$2/summary.csv"
  [ -s "$csv" ] || fail "$1: no summary: $(ls "$T/$2")"
  [ "$(sed -n 2p "$csv" | cut -d, -f1-3)" = "cam1,ok,0" ] || fail "$1: cam1 row: $(sed -n 2p "$csv")"
  sed -n 3p "$csv" | grep -q "^hung1,interrupted,$3,.*stopped by $1" || fail "$1: hung1 row: $(sed -n 3p "$csv")"
  sed -n 4p "$csv" | grep -q "^hung2,interrupted,$3," || fail "$1: hung2 row: $(sed -n 4p "$csv")"
  sed -n 5p "$csv" | grep -q "^cam2,interrupted,,.*not started" || fail "$1: cam2 row: $(sed -n 5p "$csv")"
  grep -q "stopped by $1; 4 cameras: 1 ok, 3 failed (interrupted 3)" "$T/$2.out" || fail "$1: summary line: $(cat "$T/$2.out")"
  [ -z "$(ls -A "$T/$2" | grep -v -e '^cam1\.\(yaml\|log\)$' -e '^hung[12]\.log$' -e '^summary\.\(csv\|json\)$')" ] ||
    fail "$1: left behind: $(ls -A "$T/$2")"
  hung_left && fail "$1: calibrations outlive batch"
  return 0
}
run_and_signal TERM sig
[ $rc -eq 143 ] || fail "SIGTERM: batch exit $rc, expected death by SIGTERM (143)"
check_interrupted SIGTERM sig 143

run_and_signal HUP hup
[ $rc -eq 129 ] || fail "SIGHUP: batch exit $rc, expected death by SIGHUP (129)"
check_interrupted SIGHUP hup 129

# --- SIGINT (job control, so that the background batch does not ignore it)
set -m
run_and_signal INT int
set +m
[ $rc -eq 130 ] || fail "SIGINT: batch exit $rc, expected death by SIGINT (130)"
check_interrupted SIGINT int 130

# --- SIGKILL: nothing to forward, but the calibrations die with batch and leave no temporary log
"$DECAL" batch --jobs 2 --out-dir "$T/k" "${BOARD[@]}" "$T/sets/hung1" "$T/sets/hung2" > /dev/null 2>&1 &
BATCH_PID=$!
wait_for "[ \$(hung_count) -eq 2 ]" || fail "SIGKILL: cameras did not start"
kill -KILL "$BATCH_PID"
wait "$BATCH_PID" 2>/dev/null
BATCH_PID=
wait_for '! hung_left' || fail "SIGKILL: the calibrations outlive batch"
[ -z "$(ls -A "$T/k")" ] || fail "SIGKILL: left behind: $(ls -A "$T/k")"
echo "batch_signals.sh: ok"

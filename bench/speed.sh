#!/usr/bin/env bash
# Speed benchmark: decal calibrate (the default, --model auto, and each method) vs
# mrcal-calibrate-cameras (OPENCV8 and splined) vs OpenCV calibrateCamera (rational model, C++:
# bench/opencv_calibrate.cc, no Python start-up), on the same corners; medians of several runs,
# ratios to the default side by side, and the goals (OpenCV rational >= 2x, mrcal OPENCV8 >=
# 20x the default's time) checked in CPU and in wall time; then decal batch --jobs 1 vs --jobs 2.
#
#   bench/speed.sh [BUILD_DIR]         (default build; needs decal and opencv_calibrate built)
# Environment: REPS (runs per fast tool, default 5), SLOW_REPS (mrcal, default 3),
#              D750_REPS (runs on the 186-view set, default 1 for mrcal and 3 for the rest),
#              DATASETS ("sim15 sim60 d750" by default), BATCH_CAMERAS (default 8).
# Data: simulated with decal simulate (equidistant fisheye fx 700 px, 1280x960, board 11x15
# = 165 corners, 0.3 px noise, seed 1) with 15 and 60 views; and the 186-view ultra-wide set
# /work/shared/data/mrcal-d750-samyang12mm (6016x4016, 10x10). Wall and CPU (user + sys) times
# of whole processes (start-up, file reading and writing included) for every tool alike; CPU
# time (all threads) is what a loaded machine disturbs far less; the default's screening runs on
# the machine's cores, so its wall time is below its CPU time where cores are free.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
DECAL=$PWD/$BUILD/decal
OCV=$PWD/$BUILD/opencv_calibrate
REPS=${REPS:-5}
SLOW_REPS=${SLOW_REPS:-3}
DATASETS=${DATASETS:-"sim15 sim60 d750"}
BATCH_CAMERAS=${BATCH_CAMERAS:-8}
D750=${D750:-/work/shared/data/mrcal-d750-samyang12mm}
for b in "$DECAL" "$OCV"; do [ -x "$b" ] || { echo "speed.sh: $b not built" >&2; exit 2; }; done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(uname -sr)"
echo "decal $("$DECAL" --version | cut -d' ' -f2), mrcal $(dpkg-query -W -f='${Version}' mrcal 2>/dev/null), OpenCV $(pkg-config --modversion opencv4)"
echo

now() { date +%s.%N; }
[ -x /usr/bin/time ] || { echo "speed.sh: needs /usr/bin/time (Debian package 'time')" >&2; exit 2; }
# median of the numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) print "nan"; else if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
# time_runs N LOG CMD...: runs CMD N times (output to LOG); prints "WALL CPU", the medians of
# the wall time and of the CPU time (user + sys), or "fail fail" when a run fails. With
# INNER=K (default 1) every timed sample is K runs in a row divided by K: /usr/bin/time
# counts in 10 ms steps, too coarse for a 0.05 s process.
time_runs() {
  local n=$1 log=$2; shift 2
  local k=${INNER:-1}
  local walls=() cpus=()
  for ((r = 0; r < n; r++)); do
    if ! /usr/bin/time -f "%e %U %S" -o "$T/time" \
        bash -c 'k=$1; shift; for ((i = 0; i < k; i++)); do "$@" || exit 1; done' _ "$k" "$@" >"$log" 2>&1; then
      echo "fail fail"; return
    fi
    read -r w u s < <(tail -1 "$T/time")
    walls+=("$(awk -v w="$w" -v k="$k" 'BEGIN{printf "%.4f", w / k}')")
    cpus+=("$(awk -v u="$u" -v s="$s" -v k="$k" 'BEGIN{printf "%.4f", (u + s) / k}')")
  done
  echo "$(printf '%s\n' "${walls[@]}" | median) $(printf '%s\n' "${cpus[@]}" | median)"
}

# dataset -> corners, board flags, image size, mrcal focal / fov
setup() {
  case $1 in
    sim15|sim60)
      local n=${1#sim}
      "$DECAL" simulate --lens equidistant --fx 700 --image-size 1280x960 --board 11x15 --spacing 20mm \
        --images "$n" --test-images 0 --noise 0.3 --seed 1 --out "$T/$1" >/dev/null
      CORNERS=$T/$1/corners.vnl; W=11; H=15; SPACING=20mm; SPACING_M=0.02; IW=1280; IH=960
      FOCAL=700; FOV=110; GLOB='*' ;;
    d750)
      CORNERS=$D750/corners.vnl; W=10; H=10; SPACING=77mm; SPACING_M=0.077; IW=6016; IH=4016
      FOCAL=1700; FOV=170; GLOB='frame*.JPG' ;;
  esac
}

row() { printf '%-7s %-40s %9s %9s %10s %9s  %s\n' "$@"; }
declare -A MED
for ds in $DATASETS; do
  setup "$ds"
  reps=$REPS; slow=$SLOW_REPS
  if [ "$ds" = d750 ]; then reps=${D750_REPS:-3}; slow=${D750_REPS:-1}; fi
  views=$(grep -v '^#' "$CORNERS" | awk '{print $1}' | uniq | wc -l)
  echo "== $ds: $views views x $((W * H)) corners, ${IW}x${IH}"
  row dataset tool "wall_s" "cpu_s" "wall_ratio" "cpu_ratio" "(medians; ratio = tool time / decal default time)"
  CAL=("$DECAL" calibrate --quiet --corners "$CORNERS" --board "${W}x${H}" --spacing "$SPACING"
       --image-size "${IW}x${IH}")
  fast=10; [ "$ds" = d750 ] && fast=1  # INNER for the fast tools
  export INNER=$fast
  MED[default]=$(time_runs "$reps" "$T/log" "${CAL[@]}" -o "$T/o.yaml")
  MED[decoupled]=$(time_runs "$reps" "$T/log" "${CAL[@]}" --method decoupled -o "$T/o.yaml")
  MED[decoupled-paper]=$(time_runs "$reps" "$T/log" "${CAL[@]}" --method decoupled --correction paper -o "$T/o.yaml")
  MED[zhang]=$(time_runs "$reps" "$T/log" "${CAL[@]}" --method zhang -o "$T/o.yaml")
  MED[zhang-opencv8]=$(time_runs "$reps" "$T/log" "${CAL[@]}" --method zhang --model opencv8 -o "$T/o.yaml")
  MED[opencv-rational]=$(time_runs "$reps" "$T/log" "$OCV" --corners "$CORNERS" --board "${W}x${H}" \
    --spacing "$SPACING" --image-size "${IW}x${IH}")
  MED[opencv-rational-lu]=$(time_runs "$reps" "$T/log" "$OCV" --corners "$CORNERS" --board "${W}x${H}" \
    --spacing "$SPACING" --image-size "${IW}x${IH}" --lu)
  # OpenCV's LAPACK goes to OpenBLAS, whose idle worker threads spin (CPU time, not wall);
  # decal stops them at start (tool/main.cc). The same program with them off:
  MED[opencv-rational-1thread]=$(time_runs "$reps" "$T/log" env OPENBLAS_NUM_THREADS=1 "$OCV" --corners "$CORNERS" \
    --board "${W}x${H}" --spacing "$SPACING" --image-size "${IW}x${IH}")
  export INNER=1
  MR=(/usr/bin/mrcal-calibrate-cameras --corners-cache "$CORNERS" --focal "$FOCAL" --object-spacing "$SPACING_M"
      --object-width-n "$W" --object-height-n "$H" --imagersize "$IW" "$IH" --outdir "$T")
  MED[mrcal-opencv8]=$(time_runs "$slow" "$T/log" "${MR[@]}" --lensmodel LENSMODEL_OPENCV8 "$GLOB")
  MED[mrcal-splined]=$(time_runs "$slow" "$T/log" "${MR[@]}" \
    --lensmodel "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=$FOV" "$GLOB")
  base=${MED[default]#* }
  base_wall=${MED[default]%% *}
  for tool in default decoupled decoupled-paper zhang zhang-opencv8 opencv-rational opencv-rational-lu opencv-rational-1thread \
              mrcal-opencv8 mrcal-splined; do
    read -r wall cpu <<<"${MED[$tool]}"
    n="$reps x $fast"; case $tool in mrcal-*) n=$slow ;; esac
    case $tool in default) label="decal calibrate (default: --model auto)" ;;
                  decoupled|decoupled-paper|zhang|zhang-opencv8) label="decal calibrate $tool" ;;
                  opencv-*) label="OpenCV calibrateCamera ${tool#opencv-}" ;;
                  mrcal-*) label="mrcal-calibrate-cameras ${tool#mrcal-}" ;; esac
    if [ "$cpu" = fail ] || [ "$base" = fail ]; then ratio=-; wratio=-; else
      ratio=$(awk -v a="$cpu" -v b="$base" 'BEGIN{printf "%.2fx", a/b}')
      wratio=$(awk -v a="$wall" -v b="$base_wall" 'BEGIN{printf "%.2fx", a/b}')
    fi
    row "$ds" "$label" "$wall" "$cpu" "$wratio" "$ratio" "($n runs)"
  done
  goal() {  # goal TOOL FACTOR: the tool's time over the default's, CPU and wall, against FACTOR
    read -r wall cpu <<<"${MED[$1]}"
    awk -v c="$cpu" -v w="$wall" -v bc="$base" -v bw="$base_wall" -v g="$2" -v t="$1" -v ds="$ds" 'BEGIN{
      if (c+0 <= 0 || bc+0 <= 0) { printf "%-7s goal %s >= %gx the default: not measured\n", ds, t, g; exit }
      rc = c / bc; rw = 0; if (bw + 0 > 0) rw = w / bw
      printf "%-7s goal %-16s >= %2gx the default: CPU %.2fx (%s), wall %.2fx (%s)\n", ds, t, g,
             rc, (rc >= g ? "met" : "not met"), rw, (rw >= g ? "met" : "not met") }'
  }
  goal opencv-rational 2
  goal mrcal-opencv8 20
  eval "DEFAULT_$ds=$base; DECOUPLED_$ds=${MED[decoupled]#* }; ZHANG_$ds=${MED[zhang]#* }"
  echo
done

if [[ " $DATASETS " == *" sim15 "* && " $DATASETS " == *" sim60 "* ]]; then
  echo "== cost against views (sim60 / sim15 CPU time; 4.00 = linear)"
  awk -v a="$DEFAULT_sim60" -v b="$DEFAULT_sim15" 'BEGIN{ if (a+0>0 && b+0>0) printf "decal default:   %.2f\n", a/b }'
  awk -v a="$DECOUPLED_sim60" -v b="$DECOUPLED_sim15" 'BEGIN{ if (a+0>0 && b+0>0) printf "decal decoupled: %.2f\n", a/b }'
  awk -v a="$ZHANG_sim60" -v b="$ZHANG_sim15" 'BEGIN{ if (a+0>0 && b+0>0) printf "decal zhang:     %.2f\n", a/b }'
  echo
fi

echo "== decal batch throughput: $BATCH_CAMERAS cameras of 15 views x 165 corners (different seeds)"
for ((k = 1; k <= BATCH_CAMERAS; k++)); do
  "$DECAL" simulate --lens equidistant --fx 700 --image-size 1280x960 --board 11x15 --spacing 20mm \
    --images 15 --test-images 0 --noise 0.3 --seed "$k" --out "$T/batch/cam$k" >/dev/null
done
B=("$DECAL" batch --quiet --board 11x15 --spacing 20mm --image-size 1280x960)
j1=$(time_runs "$REPS" "$T/log" "${B[@]}" --jobs 1 --out-dir "$T/bo1" "$T"/batch/cam*)
j2=$(time_runs "$REPS" "$T/log" "${B[@]}" --jobs 2 --out-dir "$T/bo2" "$T"/batch/cam*)
awk -v a="${j1%% *}" -v b="${j2%% *}" -v n="$BATCH_CAMERAS" 'BEGIN{
  printf "--jobs 1: %.3f s wall (%.2f cameras/s)\n--jobs 2: %.3f s wall (%.2f cameras/s)\nthroughput ratio jobs2/jobs1: %.2f (wall time: only meaningful on an otherwise idle machine)\n", a, n/a, b, n/b, a/b }'

#!/bin/bash
# The accuracy table of docs/results.md for one simulated set-up: simulates with `decal simulate`,
# fits OpenCV (CALIB_RATIONAL_MODEL), mrcal (LENSMODEL_OPENCV8 and a splined model) and
# `decal calibrate` on the same corners, and prints one markdown row per tool against truth
# (bench/accuracy_baselines.py and bench/accuracy_eval.cc say exactly what is measured).
#
# usage: bench/accuracy.sh [--lens stereographic] [--fx 750] [--noise 0.1] [--seed 1]
#          [--image-size 640x480] [--principal-point 318,243] [--distortion-center 315,267]
#          [--skew 0] [--images 15] [--test-images 5] [--outliers 0]
#          [--tools opencv,mrcal-opencv8,mrcal-splined,decal] [--build DIR] [--keep DIR]
#          [--seeds 1,2,3,4,5]
# --seeds runs every seed (tables per seed) and then prints the mean of each column per tool.
# Defaults are Ricolfe-Viala 2013 §IV-A: 640x480, principal point (318,243), distortion
# centre (315,267) (24 px away), 11x15 board of 19.8 mm, 15 + 5 views — except the skew
# (paper 1.09; 0 here because OpenCV and mrcal have none; pass --skew 1.09 for the paper's).
# --build: a build directory with `decal` and `accuracy_eval` (default: build, then build-*).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(dirname "$here")
lens=stereographic fx=750 noise=0.1 seed=1 size=640x480 pp=318,243 dc=315,267 skew=0
images=15 test_images=5 outliers=0 tools=opencv,mrcal-opencv8,mrcal-splined,decal build= keep= seeds=
while [ $# -gt 0 ]; do
  case "$1" in
    --lens) lens=$2 ;; --fx) fx=$2 ;; --noise) noise=$2 ;; --seed) seed=$2 ;;
    --image-size) size=$2 ;; --principal-point) pp=$2 ;; --distortion-center) dc=$2 ;;
    --skew) skew=$2 ;; --images) images=$2 ;; --test-images) test_images=$2 ;;
    --outliers) outliers=$2 ;; --tools) tools=$2 ;; --build) build=$2 ;; --keep) keep=$2 ;; --seeds) seeds=$2 ;;
    *) echo "accuracy.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
if [ -z "$build" ]; then
  for d in "$src/build" "$src"/build-*; do
    if [ -x "$d/decal" ] && [ -x "$d/accuracy_eval" ]; then build=$d; break; fi
  done
fi
[ -n "$build" ] && [ -x "$build/decal" ] && [ -x "$build/accuracy_eval" ] ||
  { echo "accuracy.sh: no build with decal and accuracy_eval (pass --build DIR)" >&2; exit 2; }
if [ -n "$keep" ]; then dir=$keep; mkdir -p "$dir"; else dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT; fi

run_seed() {  # $1 = seed, $2 = directory
  "$build/decal" simulate --lens "$lens" --fx "$fx" --image-size "$size" --board 11x15 --spacing 19.8mm \
    --principal-point "$pp" --distortion-center "$dc" --skew "$skew" --images "$images" \
    --test-images "$test_images" --noise "$noise" --outliers "$outliers" --seed "$1" --out "$2"
  echo "$lens f=$fx σ=$noise seed=$1, $size, principal point $pp, distortion centre $dc, skew $skew," \
       "$images+$test_images views, outliers $outliers"
  echo
  /usr/bin/python3 "$here/accuracy_baselines.py" --dir "$2" --eval "$build/accuracy_eval" \
    --decal "$build/decal" --tools "$tools"
}
if [ -z "$seeds" ]; then
  run_seed "$seed" "$dir/sim"
  exit 0
fi
for s in ${seeds//,/ }; do
  run_seed "$s" "$dir/sim-$s" | tee -a "$dir/rows.md"
  echo
done
echo "mean over seeds $seeds:"
echo
awk -F'|' '
  /^\| tool / && !head { print; getline; print; head = 1; next }
  /^\|/ && $2 !~ /^ *(tool|-)/ {
    name = $2; gsub(/^ +| +$/, "", name)
    if (!(name in n)) order[++k] = name
    n[name]++
    for (i = 3; i < NF; i++) if ($i ~ /[0-9]/) { sum[name, i] += $i; cnt[name, i]++ }
    cols = NF
  }
  END {
    for (j = 1; j <= k; j++) {
      name = order[j]; line = "| " name " (" n[name] " seeds)"
      for (i = 3; i < cols; i++) line = line " | " (cnt[name, i] ? sprintf("%.3f", sum[name, i] / cnt[name, i]) : "n/a")
      print line " |"
    }
  }' "$dir/rows.md"

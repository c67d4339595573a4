#!/usr/bin/env bash
# Builds decal (Release) and calibrates the bundled samples:
#   1. OpenCV's sample views (samples/opencv-left) with the default decoupled method;
#   2. Zhang's data (samples/zhang) with Zhang's method and the analytic radial model.
# Prints where each YAML went and its key numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD=${BUILD:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target decal >/dev/null
OUT=${OUT:-demo-output}
mkdir -p "$OUT"
DECAL="$BUILD/decal"

echo "== samples/opencv-left: decoupled calibration (default method)"
"$DECAL" calibrate --corners samples/opencv-left/corners.vnl --board 9x6 --spacing 25mm \
  --image-size 640x480 -o "$OUT/opencv-left.yaml" --cameramodel "$OUT/opencv-left.cameramodel" \
  --report "$OUT/opencv-left.json"

echo
echo "== samples/zhang: Zhang's method, analytic radial model poly-r-r2 (Ma-Chen-Moore)"
"$DECAL" calibrate --method zhang --model poly-r-r2 --corners samples/zhang/corners-16x16.vnl \
  --board 16x16 --object-points samples/zhang/object-points-16x16.txt --units in \
  --image-size 640x480 -o "$OUT/zhang.yaml"
echo
echo "YAML files (cv::FileStorage) are in $OUT/"

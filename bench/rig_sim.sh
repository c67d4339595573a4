#!/usr/bin/env bash
# Rig extrinsics against the truth on simulated rigs (decal simulate --rig-spec, specs in
# bench/rig_sim/): decal calibrate --camera ... (defaults), OpenCV (calibrateCamera rational +
# stereoCalibrate; fisheye calibrate + fisheye stereoCalibrate) and mrcal-calibrate-cameras
# (LENSMODEL_OPENCV8) on the same corners, and the floor: decal's joint solve started at the
# true extrinsics and board poses (bench/rig_sim_eval.cc). Errors per non-reference camera:
# rotation of R_est R_true^T (deg), |t_est - t_true| (mm, the board's unit).
# Usage: bench/rig_sim.sh [BUILD_DIR]   (default build; needs BUILD_DIR/decal, BUILD_DIR/rig_sim_eval)
set -euo pipefail
BUILD=${1:-build}
SRC=$(cd "$(dirname "$0")/.." && pwd)
DECAL=$BUILD/decal
EVAL=$BUILD/rig_sim_eval
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
BOARD=(--board 10x7 --spacing 40mm)

# name | spec | simulate flags | mrcal --focal
RIGS=("narrow-stereo|narrow-stereo.rig|--images 30 --noise 0.3 --seed 1|1000,980"
      "fisheye-stereo-past-90|fisheye-stereo.rig|--images 30 --noise 0.3 --seed 1|300,312"
      "chain3-partial|chain3.rig|--images 44 --noise 0.3 --partial 0.25 --seed 1|800,700,760"
      "narrow-stereo-partial|narrow-stereo.rig|--images 30 --noise 0.3 --partial 0.5 --seed 2|1000,980")

for rig in "${RIGS[@]}"; do
  IFS='|' read -r name spec flags focal <<< "$rig"
  D=$T/$name
  # shellcheck disable=SC2086
  "$DECAL" simulate --rig-spec "$SRC/bench/rig_sim/$spec" "${BOARD[@]}" $flags --out "$D"
  n=$(grep -c '^camera' "$SRC/bench/rig_sim/$spec")
  cams=() globs=() sizes=""
  for ((c = 0; c < n; ++c)); do
    cams+=(--camera "cam$c-*")
    globs+=("cam$c-*.png")
  done
  sizes=$(grep -o 'image-size=[0-9x]*' "$SRC/bench/rig_sim/$spec" | cut -d= -f2 | paste -sd,)
  size1=$(echo "${sizes%%,*}" | tr x ' ')
  start=$(date +%s.%N)
  "$DECAL" calibrate --corners "$D/corners.vnl" "${cams[@]}" "${BOARD[@]}" --image-size "$sizes" -o "$D/rig.yaml" \
    --quiet || echo "decal calibrate failed: exit $?" >&2
  td=$(echo "$(date +%s.%N) - $start" | bc)
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  mkdir -p "$D/mrcal"
  (cd "$D" && mrcal-calibrate-cameras --corners-cache corners.vnl --lensmodel LENSMODEL_OPENCV8 --focal "$focal" \
    --object-spacing 40 --object-width-n 10 --object-height-n 7 --imagersize $size1 --outdir "$D/mrcal" \
    "${globs[@]}" > "$D/mrcal.log" 2>&1) || echo "mrcal-calibrate-cameras failed: $(tail -1 "$D/mrcal.log")" >&2
  tm=$(echo "$(date +%s.%N) - $start" | bc)
  "$EVAL" "$D" > "$D/floor.txt" || echo "rig_sim_eval failed" >&2
  /usr/bin/python3 "$SRC/bench/rig_sim_eval.py" "$D" "$D/rig.yaml" "$D/mrcal" > "$D/others.txt" 2> "$D/others.err" ||
    echo "rig_sim_eval.py failed: $(tail -1 "$D/others.err")" >&2
  echo "== $name ($spec, $flags; $n cameras; decal $(printf %.1f "$td") s, mrcal $(printf %.1f "$tm") s)"
  grep ' model ' "$D/floor.txt" | sed 's/^floor /  decal models: /'
  /usr/bin/python3 - "$D/floor.txt" "$D/others.txt" <<'PY'
import sys, re
rows, order, notes = {}, [], []
for path in sys.argv[1:]:
    for line in open(path):
        m = re.match(r"(\S+) cam(\d+) rot_deg (\S+) trans (\S+)", line)
        if m:
            k = m.group(1)
            if k not in rows: rows[k] = {}; order.append(k)
            rows[k][int(m.group(2))] = (float(m.group(3)), float(m.group(4)))
        elif " failed: " in line:
            notes.append(line.strip())
order = [k for k in ["floor", "decal"] if k in rows] + [k for k in order if k not in ("floor", "decal")]
cams = sorted({c for r in rows.values() for c in r})
print("| method | " + " | ".join("cam%d rot deg | cam%d trans mm" % (c, c) for c in cams) + " |")
print("|---|" + "---|---|" * len(cams))
for k in order:
    print("| %s | " % k + " | ".join("%.4f | %.3f" % rows[k][c] if c in rows[k] else "- | -" for c in cams) + " |")
for n in notes: print("  " + n)
if "floor" in rows and "decal" in rows:
    f, d = rows["floor"], rows["decal"]
    ratio = lambda i: max(d[c][i] / f[c][i] for c in cams)
    others = [k for k in rows if k not in ("floor", "decal")]
    below = all(d[c][i] < rows[k][c][i] for k in others for c in cams if c in rows[k] for i in (0, 1))
    print("decal / floor (worst camera): rotation %.3f, translation %.3f; goal <= 1.05: %s; below every other tool: %s"
          % (ratio(0), ratio(1), "met" if max(ratio(0), ratio(1)) <= 1.05 else "NOT met", "yes" if below else "NO"))
PY
  echo
done

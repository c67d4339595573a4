#!/usr/bin/env bash
# Rig extrinsics against the truth on simulated rigs (decal simulate --rig-spec, specs in
# bench/rig_sim/): decal calibrate --camera ... (defaults), OpenCV (calibrateCamera rational +
# stereoCalibrate; fisheye calibrate + fisheye stereoCalibrate) and mrcal-calibrate-cameras
# (LENSMODEL_OPENCV8) on the same corners, and the floor: decal's joint solve started at the
# true extrinsics and board poses (bench/rig_sim_eval.cc). Errors per non-reference camera:
# rotation of R_est R_true^T (deg), |t_est - t_true| (mm, the board's unit).
# Usage: [SEEDS="1 2 3"] [ONLY=REGEX] bench/rig_sim.sh [BUILD_DIR]
#   (default build; needs BUILD_DIR/decal, BUILD_DIR/rig_sim_eval; ONLY: the rigs whose name matches)
set -euo pipefail
BUILD=${1:-build}
SRC=$(cd "$(dirname "$0")/.." && pwd)
DECAL=$BUILD/decal
EVAL=$BUILD/rig_sim_eval
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
BOARD=(--board 10x7 --spacing 40mm)

SEEDS=(${SEEDS:-1 2 3})

# name | spec | simulate flags | mrcal --focal
RIGS=("narrow-stereo|narrow-stereo.rig|--images 30 --noise 0.3|1000,980"
      "fisheye-stereo-past-90|fisheye-stereo.rig|--images 30 --noise 0.3|300,312"
      "chain3-partial|chain3.rig|--images 44 --noise 0.3 --partial 0.25|800,700,760"
      "narrow-stereo-partial|narrow-stereo.rig|--images 30 --noise 0.3 --partial 0.5|1000,980")

for rig in "${RIGS[@]}"; do
  IFS='|' read -r name spec flags focal <<< "$rig"
  [[ -z ${ONLY:-} || $name =~ $ONLY ]] || continue
  n=$(grep -c '^camera' "$SRC/bench/rig_sim/$spec")
  cams=() globs=()
  for ((c = 0; c < n; ++c)); do
    cams+=(--camera "cam$c-*")
    globs+=("cam$c-*.png")
  done
  sizes=$(grep -o 'image-size=[0-9x]*' "$SRC/bench/rig_sim/$spec" | cut -d= -f2 | paste -sd,)
  size1=$(echo "${sizes%%,*}" | tr x ' ')
  all=$T/$name.rows
  : > "$all"
  td=0 tm=0
  for seed in "${SEEDS[@]}"; do
    D=$T/$name-$seed
    # shellcheck disable=SC2086
    "$DECAL" simulate --rig-spec "$SRC/bench/rig_sim/$spec" "${BOARD[@]}" $flags --seed "$seed" --out "$D"
    start=$(date +%s.%N)
    "$DECAL" calibrate --corners "$D/corners.vnl" "${cams[@]}" "${BOARD[@]}" --image-size "$sizes" -o "$D/rig.yaml" \
      --quiet || echo "decal calibrate failed: exit $?" >&2
    td=$(echo "$td + $(date +%s.%N) - $start" | bc)
    start=$(date +%s.%N)
    mkdir -p "$D/mrcal"
    # shellcheck disable=SC2086
    (cd "$D" && mrcal-calibrate-cameras --corners-cache corners.vnl --lensmodel LENSMODEL_OPENCV8 --focal "$focal" \
      --object-spacing 40 --object-width-n 10 --object-height-n 7 --imagersize $size1 --outdir "$D/mrcal" \
      "${globs[@]}" > "$D/mrcal.log" 2>&1) || echo "mrcal-calibrate-cameras failed: $(tail -1 "$D/mrcal.log")" >&2
    tm=$(echo "$tm + $(date +%s.%N) - $start" | bc)
    "$EVAL" "$D" > "$D/floor.txt" || echo "rig_sim_eval failed" >&2
    /usr/bin/python3 "$SRC/bench/rig_sim_eval.py" "$D" "$D/rig.yaml" "$D/mrcal" > "$D/others.txt" 2> "$D/others.err" ||
      echo "rig_sim_eval.py failed: $(tail -1 "$D/others.err")" >&2
    cat "$D/floor.txt" "$D/others.txt" >> "$all"
  done
  echo "== $name ($spec, $flags; $n cameras; seeds ${SEEDS[*]}; mean time decal $(echo "$td / ${#SEEDS[@]}" | bc -l | xargs printf %.1f) s, mrcal $(echo "$tm / ${#SEEDS[@]}" | bc -l | xargs printf %.1f) s)"
  grep ' model ' "$all" | sort | uniq -c | sed 's/ floor / decal models: /'
  /usr/bin/python3 - "$all" "${#SEEDS[@]}" <<'PY'
import sys, re, math
rows, order, notes = {}, [], {}
for line in open(sys.argv[1]):
    m = re.match(r"(\S+) cam(\d+) rot_deg (\S+) trans (\S+)", line)
    if m:
        k = m.group(1)
        if k not in rows: rows[k] = {}; order.append(k)
        rows[k].setdefault(int(m.group(2)), []).append((float(m.group(3)), float(m.group(4))))
    elif " failed: " in line:
        k, why = line.strip().split(" failed: ", 1)
        notes.setdefault(k, set()).add(why)
seeds = int(sys.argv[2])
order = [k for k in ["floor", "decal"] if k in rows] + [k for k in order if k not in ("floor", "decal")]
cams = sorted({c for r in rows.values() for c in r})
rms = lambda v, i: math.sqrt(sum(x[i] ** 2 for x in v) / len(v))
print("RMS over seeds of the errors (runs that finished / seeds):")
print("| method | " + " | ".join("cam%d rot deg | cam%d trans mm" % (c, c) for c in cams) + " | runs |")
print("|---|" + "---|---|" * len(cams) + "---|")
for k in order:
    runs = min(len(rows[k].get(c, [])) for c in cams)
    print("| %s | " % k + " | ".join("%.4f | %.3f" % (rms(rows[k][c], 0), rms(rows[k][c], 1)) if c in rows[k] else "- | -"
                                     for c in cams) + " | %d/%d |" % (runs, seeds))
for k, why in notes.items():
    print("  %s failed %dx: %s" % (k, seeds - min([len(rows.get(k, {}).get(c, [])) for c in cams]), "; ".join(sorted(why))))
if "floor" in rows and "decal" in rows:
    f, d = rows["floor"], rows["decal"]
    ratio = lambda i: max(rms(d[c], i) / rms(f[c], i) for c in cams)
    others = [k for k in rows if k not in ("floor", "decal") and all(len(rows[k].get(c, [])) == seeds for c in cams)]
    worse = ["%s cam%d %s" % (k, c, ("rot", "trans")[i]) for k in others for c in cams for i in (0, 1)
             if not rms(d[c], i) < rms(rows[k][c], i)]
    print("decal / floor (worst camera): rotation %.3f, translation %.3f; goal <= 1.05: %s; below every tool that ran: %s"
          % (ratio(0), ratio(1), "met" if max(ratio(0), ratio(1)) <= 1.05 else "NOT met",
             "yes" if not worse else "NO (" + ", ".join(worse) + ")"))
PY
  echo
done

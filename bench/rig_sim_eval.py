#!/usr/bin/python3
# Extrinsic errors against the truth of `decal simulate --rig-spec` for bench/rig_sim.sh:
# decal's RIG.yaml (camN: R, T), mrcal-calibrate-cameras' .cameramodel files (rt_cam_ref,
# camera 0 at the reference), and OpenCV run here on the same corners:
#   rational: cv2.calibrateCamera (CALIB_RATIONAL_MODEL) per camera, then cv2.stereoCalibrate
#     (CALIB_USE_INTRINSIC_GUESS | CALIB_RATIONAL_MODEL) per pair on the corners both views
#     hold; fisheye: cv2.fisheye.calibrate per camera, cv2.fisheye.stereoCalibrate per pair.
#   A camera sharing no frame with camera 0 is placed through the pair path of most shared
#   frames (maximum spanning tree), X_c = R_pc X_p + T_pc composed along it.
# Error per non-reference camera: rotation = angle of R_est R_true^T (deg), translation =
# |t_est - t_true| (board unit). Prints "METHOD camC rot_deg R trans T" or "METHOD failed: why".
# Usage: rig_sim_eval.py SIM_DIR DECAL_RIG_YAML MRCAL_DIR
import glob, os, sys

import cv2
import numpy as np

sim, decal_yaml, mrcal_dir = sys.argv[1:4]
fs = cv2.FileStorage(os.path.join(sim, "rig-truth.yaml"), cv2.FILE_STORAGE_READ)
W, H = int(fs.getNode("board_width").real()), int(fs.getNode("board_height").real())
S = fs.getNode("square_size").real()
cams = fs.getNode("cameras")
nc = cams.size()
truth, sizes = [], []
for c in range(nc):
    n = cams.at(c)
    R, _ = cv2.Rodrigues(n.getNode("rvec").mat().reshape(3))
    truth.append((R, n.getNode("tvec").mat().reshape(3)))
    sizes.append((int(n.getNode("image_width").real()), int(n.getNode("image_height").real())))

board = np.array([[c * S, r * S, 0] for r in range(H) for c in range(W)], np.float64)
views = [dict() for _ in range(nc)]  # camera -> frame -> (present mask, points)
rows = {}
for line in open(os.path.join(sim, "corners.vnl")):
    if line.startswith("#"):
        continue
    name, x, y, _ = line.split()
    rows.setdefault(name, []).append((np.nan, np.nan) if x == "-" else (float(x), float(y)))
for name, pts in rows.items():
    cam, frame = name[3:-4].split("-")
    p = np.array(pts)
    views[int(cam)][frame] = (~np.isnan(p[:, 0]), p)


def error(c, R, T):
    Rt, tt = truth[c]
    d, _ = cv2.Rodrigues(R @ Rt.T)
    return np.degrees(np.linalg.norm(d)), np.linalg.norm(np.asarray(T).reshape(3) - tt)


def report(method, rig):
    for c in range(1, nc):
        r, t = error(c, *rig[c])
        print("%s cam%d rot_deg %.6f trans %.6f" % (method, c, r, t))


def tree():  # parent of each camera by shared frames (Prim from camera 0)
    shared = lambda a, b: len(set(views[a]) & set(views[b]))
    parent, done = {0: None}, [0]
    while len(done) < nc:
        best = max(((shared(a, b), a, b) for a in done for b in range(nc) if b not in done))
        if best[0] == 0:
            raise RuntimeError("camera %d shares no frame" % best[2])
        parent[best[2]] = best[1]
        done.append(best[2])
    return parent, done


def chain(pair_pose):
    parent, order = tree()
    rig = {0: (np.eye(3), np.zeros(3))}
    for c in order[1:]:
        p = parent[c]
        R, T = pair_pose(p, c)
        Rp, Tp = rig[p]
        rig[c] = (R @ Rp, R @ Tp + np.asarray(T).reshape(3))
    return rig


def own_views(c, complete_only=False):
    obj, img = [], []
    for f, (m, p) in sorted(views[c].items()):
        if complete_only and not m.all():
            continue
        obj.append(board[m].astype(np.float32))
        img.append(p[m].astype(np.float32))
    return obj, img


def run(method, fn):
    try:
        report(method, fn())
    except Exception as e:  # noqa: BLE001 (the tool's own refusal is the result)
        print("%s failed: %s" % (method, str(e).strip().splitlines()[-1][:160]))


# decal
d = cv2.FileStorage(decal_yaml, cv2.FILE_STORAGE_READ)
run("decal", lambda: {c: (d.getNode("cam%d" % c).getNode("R").mat(), d.getNode("cam%d" % c).getNode("T").mat())
                      for c in range(nc)})


# mrcal
def mrcal_rig():
    import mrcal
    rig = {}
    for c in range(nc):
        files = glob.glob(os.path.join(mrcal_dir, "camera*-%d.cameramodel" % c))
        if not files:
            raise RuntimeError("no camera-%d.cameramodel (mrcal-calibrate-cameras failed)" % c)
        rt = mrcal.cameramodel(files[0]).extrinsics_rt_fromref()
        R, _ = cv2.Rodrigues(rt[:3])
        rig[c] = (R, rt[3:])
    return rig


run("mrcal-opencv8", mrcal_rig)

# OpenCV rational
crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
cal = {}


def rational_pair(a, b):
    if a not in cal:
        cal[a] = cv2.calibrateCamera(*own_views(a), sizes[a], None, None, flags=cv2.CALIB_RATIONAL_MODEL, criteria=crit)[1:3]
    if b not in cal:
        cal[b] = cv2.calibrateCamera(*own_views(b), sizes[b], None, None, flags=cv2.CALIB_RATIONAL_MODEL, criteria=crit)[1:3]
    obj, ia, ib = [], [], []
    for f in sorted(set(views[a]) & set(views[b])):
        m = views[a][f][0] & views[b][f][0]
        if m.sum() < 6:
            continue
        obj.append(board[m].astype(np.float32))
        ia.append(views[a][f][1][m].astype(np.float32))
        ib.append(views[b][f][1][m].astype(np.float32))
    r = cv2.stereoCalibrate(obj, ia, ib, *cal[a], *cal[b], sizes[a],
                            flags=cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_RATIONAL_MODEL, criteria=crit)
    return r[5], r[6]


run("opencv-rational", lambda: chain(rational_pair))

# OpenCV fisheye
fcal = {}
FFLAGS = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW


def fisheye_pair(a, b, complete_only):
    for c in (a, b):
        if c not in fcal:
            obj, img = own_views(c, complete_only)
            obj = [o.reshape(-1, 1, 3).astype(np.float64) for o in obj]
            img = [i.reshape(-1, 1, 2).astype(np.float64) for i in img]
            _, K, D, _, _ = cv2.fisheye.calibrate(obj, img, sizes[c], None, None, flags=FFLAGS, criteria=crit)
            fcal[c] = (K, D)
    obj, ia, ib = [], [], []
    for f in sorted(set(views[a]) & set(views[b])):
        m = views[a][f][0] & views[b][f][0]
        if complete_only and not m.all():
            continue
        obj.append(board[m].reshape(-1, 1, 3).astype(np.float64))
        ia.append(views[a][f][1][m].reshape(-1, 1, 2).astype(np.float64))
        ib.append(views[b][f][1][m].reshape(-1, 1, 2).astype(np.float64))
    r = cv2.fisheye.stereoCalibrate(obj, ia, ib, *fcal[a], *fcal[b], sizes[a],
                                    flags=cv2.fisheye.CALIB_USE_INTRINSIC_GUESS | cv2.fisheye.CALIB_FIX_SKEW, criteria=crit)
    return r[5], r[6]


run("opencv-fisheye", lambda: chain(lambda a, b: fisheye_pair(a, b, False)))
if any(not m.all() for v in views for (m, _) in v.values()):
    fcal.clear()
    run("opencv-fisheye-complete-views-only", lambda: chain(lambda a, b: fisheye_pair(a, b, True)))

#!/usr/bin/python3
"""Fits the baselines of the accuracy table of docs/results.md on one `decal simulate` directory and
scores every tool with bench/accuracy_eval (the same code for all, against truth.yaml).

usage: accuracy_baselines.py --dir SIMDIR --eval ACCURACY_EVAL [--decal DECAL]
                             [--tools opencv,mrcal-opencv8,mrcal-splined,decal,decal-zhang]

Tools (each writes MODEL + POSES into SIMDIR/fits/, then one table row):
  opencv          cv2.calibrateCamera, CALIB_RATIONAL_MODEL (k1 k2 p1 p2 k3 k4 k5 k6, no skew),
                  run to convergence (100 iterations, eps 1e-15); written as an mrcal
                  LENSMODEL_OPENCV8 .cameramodel (same projection as cv2.projectPoints).
  mrcal-opencv8   mrcal-calibrate-cameras --lensmodel LENSMODEL_OPENCV8
  mrcal-splined   mrcal-calibrate-cameras --lensmodel
                  LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=F, F = the
                  horizontal field of view of the mrcal-opencv8 fit + 10% (rounded up)
                  |dfx|.. of a splined model are those of its stereographic core.
  decal           decal calibrate (default method), when `decal help calibrate` works
  decal-zhang     decal calibrate --method zhang
  decal-refine    decal calibrate --refine (the default since refinement is on by default)
  decal-norefine  decal calibrate --no-refine (the correction, fit and Zhang's pin-hole only)
  decal-warp      decal calibrate --board-warp (the board's bow refined too)
mrcal runs with its default outlier rejection, --skip-calobject-warp-solve (the simulated
board is flat) and --focal = the truth's fx (only its initial guess). Frames of mrcal's
solution are the training images in corners.vnl order (train-000, train-001, ...).
"""
import argparse
import glob
import math
import os
import subprocess
import sys

import cv2
import numpy as np


def read_truth(path):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    t = dict(
        W=int(fs.getNode("image_width").real()), H=int(fs.getNode("image_height").real()),
        bw=int(fs.getNode("board_width").real()), bh=int(fs.getNode("board_height").real()),
        spacing=fs.getNode("square_size").real(), unit=fs.getNode("length_unit").string(),
        fx=fs.getNode("fx").real(), object_points=fs.getNode("object_points").mat())
    fs.release()
    return t


def read_corners(path):
    """corners.vnl -> ordered list of (name, Nx2 array)"""
    views, order = {}, []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            name, x, y, _ = line.split()
            if name not in views:
                views[name] = []
                order.append(name)
            views[name].append((float(x), float(y)))
    return [(n, np.array(views[n])) for n in order]


def write_poses(path, names, rvecs, tvecs):
    with open(path, "w") as f:
        f.write("# name rx ry rz tx ty tz (cam_from_board)\n")
        for n, r, t in zip(names, rvecs, tvecs):
            r, t = np.ravel(r), np.ravel(t)
            f.write("%s %s\n" % (n, " ".join("%.17g" % v for v in list(r) + list(t))))


def fit_opencv(truth, train, out):
    import mrcal
    obj = truth["object_points"].astype(np.float32)
    objs = [obj for _ in train]
    imgs = [q.astype(np.float32).reshape(-1, 1, 2) for _, q in train]
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-15)
    rms, K, dist, rvecs, tvecs = cv2.calibrateCamera(
        objs, imgs, (truth["W"], truth["H"]), None, None, flags=cv2.CALIB_RATIONAL_MODEL,
        criteria=crit)
    d = np.ravel(dist)[:8]
    intr = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]] + list(d))
    model = os.path.join(out, "opencv.cameramodel")
    mrcal.cameramodel(intrinsics=("LENSMODEL_OPENCV8", intr),
                      imagersize=np.array([truth["W"], truth["H"]])).write(model)
    poses = os.path.join(out, "opencv.poses")
    write_poses(poses, [n for n, _ in train], rvecs, tvecs)
    return model, poses


def fit_mrcal(truth, simdir, train, out, lensmodel, tag):
    import mrcal
    outdir = os.path.join(out, tag)
    os.makedirs(outdir, exist_ok=True)
    cmd = ["mrcal-calibrate-cameras", "--corners-cache", os.path.join(simdir, "corners.vnl"),
           "--lensmodel", lensmodel, "--focal", "%.17g" % truth["fx"],
           "--object-spacing", "%.17g" % truth["spacing"],
           "--object-width-n", str(truth["bw"]), "--object-height-n", str(truth["bh"]),
           "--imagersize", str(truth["W"]), str(truth["H"]),
           "--skip-calobject-warp-solve", "--outdir", outdir, "train-*.png"]
    with open(os.path.join(outdir, "log.txt"), "w") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT, cwd=simdir)
    model = glob.glob(os.path.join(outdir, "*.cameramodel"))[0]
    m = mrcal.cameramodel(model)
    oi = m.optimization_inputs()
    frames = oi["frames_rt_toref"]
    if len(frames) != len(train):
        raise RuntimeError("%s: %d frames for %d images" % (tag, len(frames), len(train)))
    poses = os.path.join(out, tag + ".poses")
    write_poses(poses, [n for n, _ in train], frames[:, :3], frames[:, 3:])
    return model, poses, m


def horizontal_fov_deg(m, truth):
    import mrcal
    cy = (truth["H"] - 1) / 2.0
    v = mrcal.unproject(np.array([[0.0, cy], [truth["W"] - 1.0, cy]]), *m.intrinsics(),
                        normalize=True)
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(v[0], v[1]))))))


def decal_works(decal):
    return decal and subprocess.run([decal, "help", "calibrate"], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL).returncode == 0


def fit_decal(decal, truth, simdir, out, tag, extra):
    model = os.path.join(out, tag + ".yaml")
    cmd = [decal, "calibrate", "--corners", os.path.join(simdir, "corners.vnl"),
           "--board", "%dx%d" % (truth["bw"], truth["bh"]),
           "--spacing", "%.17g%s" % (truth["spacing"], truth["unit"]),
           "--image-size", "%dx%d" % (truth["W"], truth["H"]), "-o", model, "--quiet"] + extra
    with open(os.path.join(out, tag + ".log"), "w") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    return model, None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--decal")
    ap.add_argument("--tools", default="opencv,mrcal-opencv8,mrcal-splined,decal")
    a = ap.parse_args()
    truth = read_truth(os.path.join(a.dir, "truth.yaml"))
    train = read_corners(os.path.join(a.dir, "corners.vnl"))
    out = os.path.join(a.dir, "fits")
    os.makedirs(out, exist_ok=True)
    header = True
    mrcal8 = None
    notes = []
    for tool in a.tools.split(","):
        try:
            if tool == "opencv":
                model, poses = fit_opencv(truth, train, out)
            elif tool == "mrcal-opencv8":
                model, poses, mrcal8 = fit_mrcal(truth, a.dir, train, out, "LENSMODEL_OPENCV8", tool)
            elif tool == "mrcal-splined":
                if mrcal8 is None:
                    _, _, mrcal8 = fit_mrcal(truth, a.dir, train, out, "LENSMODEL_OPENCV8", "mrcal-opencv8")
                fov = math.ceil(1.1 * horizontal_fov_deg(mrcal8, truth))
                lm = "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=%d" % fov
                model, poses, _ = fit_mrcal(truth, a.dir, train, out, lm, tool)
                notes.append("mrcal-splined: " + lm)
            elif tool in ("decal", "decal-zhang", "decal-refine", "decal-norefine", "decal-warp"):
                if not decal_works(a.decal):
                    print("| %s | not available: `decal calibrate` does not exist yet | | | | | | | | |" % tool)
                    continue
                extra = {"decal": [], "decal-zhang": ["--method", "zhang"],
                         "decal-refine": ["--refine"], "decal-norefine": ["--no-refine"],
                         "decal-warp": ["--board-warp"]}[tool]
                model, poses = fit_decal(a.decal, truth, a.dir, out, tool, extra)
            else:
                raise RuntimeError("unknown tool " + tool)
        except (subprocess.CalledProcessError, RuntimeError, cv2.error) as e:
            print("| %s | failed: %s | | | | | | | | |" % (tool, str(e).splitlines()[0]))
            continue
        cmd = [a.eval, "--truth", os.path.join(a.dir, "truth.yaml"), "--model", model,
               "--test-corners", os.path.join(a.dir, "test-corners.vnl"), "--label", tool]
        if poses:
            cmd += ["--poses", poses]
        if header:
            cmd.append("--header")
            header = False
        sys.stdout.flush()
        subprocess.run(cmd, check=False)
        sys.stdout.flush()
    for n in notes:
        print("\n" + n)


if __name__ == "__main__":
    main()

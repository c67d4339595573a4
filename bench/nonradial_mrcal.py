#!/usr/bin/python3
"""mrcal's splined fit of a decal simulation's corners for bench/nonradial.sh.

usage: nonradial_mrcal.py CORNERS.vnl SEED.yaml SEED.cameramodel OUT.cameramodel

mrcal-calibrate-cameras seeds every board pose by a pin-hole solvePnP, which refuses views whose
corners reach past 90 degrees ("the chessboard is behind us"), so this seeds mrcal.optimize itself:
the lens model, its intrinsics (LENSMODEL_SPLINED_STEREOGRAPHIC, the grid decal's --cameramodel
export chose for the observed region) and the board poses from a decal kannala-brandt calibration
(SEED.yaml's extrinsic_parameters, SEED.cameramodel). Then mrcal's own solve as
mrcal-calibrate-cameras runs it: intrinsics core first, then everything, with its outlier rejection
and regularization, the board flat (the simulated board is). Board units: the YAML's (mm).
"""
import sys

import cv2
import mrcal
import numpy as np


def main():
    corners, seed_yaml, seed_model, out = sys.argv[1:5]
    fs = cv2.FileStorage(seed_yaml, cv2.FILE_STORAGE_READ)
    W, H = int(fs.getNode("board_width").real()), int(fs.getNode("board_height").real())
    spacing = fs.getNode("square_size").real()
    extr = fs.getNode("extrinsic_parameters").mat()
    names = [fs.getNode("image_names").at(i).string() for i in range(fs.getNode("image_names").size())]
    fs.release()
    views = {}
    for line in open(corners):
        if line.startswith("#") or not line.strip():
            continue
        n, x, y, _ = line.split()
        views.setdefault(n, []).append((np.nan, np.nan) if x == "-" else (float(x), float(y)))
    obs = np.zeros((len(names), H, W, 3))
    for i, n in enumerate(names):
        q = np.array(views[n]).reshape(H, W, 2)
        obs[i, :, :, :2] = np.nan_to_num(q)
        obs[i, :, :, 2] = np.where(np.isnan(q[:, :, 0]), -1.0, 1.0)
    seed = mrcal.cameramodel(seed_model)
    lensmodel, intrinsics = seed.intrinsics()
    oi = dict(
        intrinsics=intrinsics[np.newaxis, :].copy(),
        extrinsics_rt_fromref=np.zeros((0, 6)),
        frames_rt_toref=np.ascontiguousarray(extr[:, :6], dtype=float),
        points=None, observations_board=obs,
        indices_frame_camintrinsics_camextrinsics=np.array([[i, 0, -1] for i in range(len(names))], dtype=np.int32),
        observations_point=None, indices_point_camintrinsics_camextrinsics=None,
        lensmodel=lensmodel, imagersizes=np.array([seed.imagersize()], dtype=np.int32),
        calobject_warp=None, do_optimize_calobject_warp=False,
        calibration_object_spacing=spacing, point_min_range=1.0, point_max_range=1e6,
        do_apply_regularization=True, verbose=False)
    oi.update(do_optimize_intrinsics_core=True, do_optimize_intrinsics_distortions=False,
              do_optimize_extrinsics=False, do_optimize_frames=True, do_apply_outlier_rejection=False)
    mrcal.optimize(**oi)
    oi.update(do_optimize_intrinsics_distortions=True, do_apply_outlier_rejection=True)
    stats = mrcal.optimize(**oi)
    mrcal.cameramodel(optimization_inputs=oi, icam_intrinsics=0).write(out)
    print("mrcal splined (%s): RMS %.4f px" % (lensmodel, stats["rms_reproj_error__pixels"]))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""OpenCV's own calibrations on one corners.vnl, for bench/export_error.sh: cv2.fisheye.calibrate
(the law of the fisheye keys and ROS equidistant) and cv2.calibrateCamera with CALIB_RATIONAL_MODEL
(the law of camera_matrix/distortion_coefficients and ROS rational_polynomial), each its RMS
reprojection error over every corner, or why it failed.

usage: export_error_baselines.py CORNERS.vnl W H SPACING IMAGE_W IMAGE_H
"""
import sys

import cv2
import numpy as np


def read_corners(path, n):
    views, order = {}, []
    for line in open(path):
        if line.startswith('#') or not line.strip():
            continue
        name, x, y = line.split()[:3]
        if name not in views:
            views[name] = []
            order.append(name)
        views[name].append(None if x == '-' else (float(x), float(y)))
    return [views[k] for k in order if len(views[k]) == n]


def main():
    path, W, H, spacing, iw, ih = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
    board = np.array([(c * spacing, r * spacing, 0.0) for r in range(H) for c in range(W)])
    obj, img = [], []
    for v in read_corners(path, W * H):
        keep = [i for i, p in enumerate(v) if p is not None]
        if len(keep) < 8:
            continue
        obj.append(board[keep].astype(np.float64))
        img.append(np.array([v[i] for i in keep], dtype=np.float64))
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    try:
        K = np.eye(3)
        D = np.zeros(4)
        flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
        rms, K, D, _, _ = cv2.fisheye.calibrate([o.reshape(-1, 1, 3) for o in obj], [i.reshape(-1, 1, 2) for i in img],
                                                (iw, ih), K, D, flags=flags, criteria=crit)
        print('opencv cv2.fisheye.calibrate: RMS %.4f px' % rms)
    except cv2.error as e:
        print('opencv cv2.fisheye.calibrate: fails (%s)' % str(e).strip().splitlines()[-1][:80])
    try:
        rms, K, D, _, _ = cv2.calibrateCamera([o.astype(np.float32) for o in obj], [i.astype(np.float32) for i in img],
                                              (iw, ih), None, None, flags=cv2.CALIB_RATIONAL_MODEL, criteria=crit)
        print('opencv cv2.calibrateCamera rational: RMS %.4f px' % rms)
    except cv2.error as e:
        print('opencv cv2.calibrateCamera rational: fails (%s)' % str(e).strip().splitlines()[-1][:80])


main()

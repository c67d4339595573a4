# Loads decal's rig exports with their consumers' own readers and checks them against what
# the C++ test (tests/rig/export_test.cc) knows of the rig: expected.json beside the files.
#   cameramodel: mrcal.cameramodel() of each, extrinsics_rt_fromref() = the rig's rt_cam_ref,
#                and mrcal.rectified_system + rectification_maps + stereo_range accept the pair
#   ros:         PyYAML, the keys and shapes of camera_calibration_parsers, and R, P equal to
#                cv2.stereoRectify (cv2.fisheye.stereoRectify) on the same K, D, R, T (metres)
#   kalibr:      PyYAML, T_cn_cnm1 = the expected chain (metres), and each camera's points
#                projected with Kalibr's formulas (written here from its documentation) equal to
#                decal's pixels
# Usage: /usr/bin/python3 check_exports.py MODE DIR  (exit 0 = pass; a failed assert = fail)
import json
import math
import sys

import numpy as np

mode, folder = sys.argv[1], sys.argv[2]
exp = json.load(open(folder + "/expected.json"))


def check_cameramodel():
    import mrcal
    models = []
    for cam in exp["cameras"]:
        m = mrcal.cameramodel(cam["path"])
        rt = m.extrinsics_rt_fromref()
        assert np.allclose(rt, cam["rt_cam_ref"], rtol=0, atol=1e-12), (cam["path"], rt, cam["rt_cam_ref"])
        assert tuple(m.imagersize()) == tuple(cam["imagersize"])
        models.append(m)
    rect, meta = mrcal.rectified_system(models[:2], az_fov_deg=40, el_fov_deg=30, return_metadata=True)
    assert abs(meta["baseline"] - exp["baseline"]) < 1e-9 * exp["baseline"], (meta["baseline"], exp["baseline"])
    maps = mrcal.rectification_maps(models[:2], rect)
    assert maps[0].shape[:2] == maps[1].shape[:2]
    # a point 2 m ahead: its disparity gives its range back
    p_ref = np.array([100.0, 50.0, 2000.0])
    q = [mrcal.project(mrcal.transform_point_rt(r.extrinsics_rt_fromref(), p_ref), *r.intrinsics()) for r in rect]
    assert abs(q[0][1] - q[1][1]) < 1e-6, q
    disparity = q[0][0] - q[1][0]
    rng = mrcal.stereo_range(np.array([[disparity]]), rect, disparity_scale=1, qrect0=q[0].reshape(1, 1, 2))
    p0 = mrcal.transform_point_rt(rect[0].extrinsics_rt_fromref(), p_ref)
    assert abs(float(np.ravel(rng)[0]) - np.linalg.norm(p0)) < 1e-6 * np.linalg.norm(p0), (rng, np.linalg.norm(p0))


def check_ros():
    import cv2
    import yaml
    docs = [yaml.safe_load(open(c["path"])) for c in exp["cameras"]]
    for d, c in zip(docs, exp["cameras"]):
        for key in ("image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
                    "distortion_coefficients", "rectification_matrix", "projection_matrix"):
            assert key in d, key
        for key, shape in (("camera_matrix", (3, 3)), ("rectification_matrix", (3, 3)), ("projection_matrix", (3, 4))):
            assert (d[key]["rows"], d[key]["cols"]) == shape, key
            assert len(d[key]["data"]) == shape[0] * shape[1] and all(isinstance(v, float) or isinstance(v, int) for v in d[key]["data"]), key
        assert d["image_width"] == c["size"][0] and d["image_height"] == c["size"][1]
    first, second = exp["left"], 1 - exp["left"]  # which file is the left camera of cv2's pair
    K = [np.array(docs[i]["camera_matrix"]["data"], float).reshape(3, 3) for i in (first, second)]
    D = [np.array(docs[i]["distortion_coefficients"]["data"], float) for i in (first, second)]
    size = tuple(exp["cameras"][0]["size"])
    R = np.array(exp["R"], float).reshape(3, 3)
    T = np.array(exp["T_metres"], float).reshape(3, 1)
    if docs[0]["distortion_model"] == "equidistant" and docs[1]["distortion_model"] == "equidistant":
        R1, R2, P1, P2, Q = cv2.fisheye.stereoRectify(K[0], D[0], K[1], D[1], size, R, T, cv2.fisheye.CALIB_ZERO_DISPARITY,
                                                      newImageSize=size, balance=0.0, fov_scale=1.0)
    else:
        assert docs[0]["distortion_model"] == "rational_polynomial"
        R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(K[0], D[0], K[1], D[1], size, R, T, flags=cv2.CALIB_ZERO_DISPARITY,
                                                    alpha=-1, newImageSize=size)
    got = {k: np.array(docs[i][key]["data"], float).reshape(shape) for k, i, key, shape in (
        ("R1", first, "rectification_matrix", (3, 3)), ("R2", second, "rectification_matrix", (3, 3)),
        ("P1", first, "projection_matrix", (3, 4)), ("P2", second, "projection_matrix", (3, 4)))}
    for k, want in (("R1", R1), ("R2", R2), ("P1", P1), ("P2", P2)):
        assert np.allclose(got[k], want, rtol=1e-9, atol=1e-9), (k, got[k], want)
    f, B = got["P2"][0, 0], np.linalg.norm(T)
    assert abs(got["P2"][0, 3] + f * B) < 1e-9 * f * B, ("P2[0][3] is not -fx' B (m)", got["P2"][0, 3], -f * B)


# Kalibr's projections, from its wiki ("Supported models") and the models' papers.
def radtan(p, k, x):
    k1, k2, r1, r2 = k
    xn, yn = x[0] / x[2], x[1] / x[2]
    r2n = xn * xn + yn * yn
    rad = 1 + k1 * r2n + k2 * r2n * r2n
    xd = xn * rad + 2 * r1 * xn * yn + r2 * (r2n + 2 * xn * xn)
    yd = yn * rad + r1 * (r2n + 2 * yn * yn) + 2 * r2 * xn * yn
    return p[0] * xd + p[2], p[1] * yd + p[3]


def equidistant(p, k, x):
    r = math.hypot(x[0], x[1])
    th = math.atan2(r, x[2])
    thd = th * (1 + k[0] * th**2 + k[1] * th**4 + k[2] * th**6 + k[3] * th**8)
    s = thd / r if r > 0 else 1.0 / x[2]
    return p[0] * x[0] * s + p[2], p[1] * x[1] * s + p[3]


def ds(p, x):
    xi, alpha, fu, fv, pu, pv = p
    d1 = math.sqrt(x[0]**2 + x[1]**2 + x[2]**2)
    zz = xi * d1 + x[2]
    d2 = math.sqrt(x[0]**2 + x[1]**2 + zz**2)
    den = alpha * d2 + (1 - alpha) * zz
    return fu * x[0] / den + pu, fv * x[1] / den + pv


def eucm(p, x):
    alpha, beta, fu, fv, pu, pv = p
    d = math.sqrt(beta * (x[0]**2 + x[1]**2) + x[2]**2)
    den = alpha * d + (1 - alpha) * x[2]
    return fu * x[0] / den + pu, fv * x[1] / den + pv


def check_kalibr():
    import yaml
    doc = yaml.safe_load(open(exp["path"]))
    assert sorted(doc.keys()) == ["cam%d" % i for i in range(len(exp["cameras"]))], doc.keys()
    for i, c in enumerate(exp["cameras"]):
        cam = doc["cam%d" % i]
        assert cam["camera_model"] == c["camera_model"] and cam["distortion_model"] == c["distortion_model"], (i, cam)
        assert cam["resolution"] == c["resolution"], cam["resolution"]
        assert ("T_cn_cnm1" in cam) == (i > 0)
        if i > 0:
            T = np.array(cam["T_cn_cnm1"], float)
            assert T.shape == (4, 4)
            assert np.allclose(T, np.array(c["T_cn_cnm1"], float), rtol=0, atol=1e-12), (T, c["T_cn_cnm1"])
        p, k = cam["intrinsics"], cam["distortion_coeffs"]
        model = cam["camera_model"] + "-" + cam["distortion_model"]
        worst = 0.0
        for X, q in zip(c["points"], c["pixels"]):
            if model == "pinhole-radtan":
                assert len(p) == 4 and len(k) == 4
                u = radtan(p, k, X)
            elif model == "pinhole-equidistant":
                assert len(p) == 4 and len(k) == 4
                u = equidistant(p, k, X)
            elif model == "ds-none":
                assert len(p) == 6 and k == []
                u = ds(p, X)
            elif model == "eucm-none":
                assert len(p) == 6 and k == []
                u = eucm(p, X)
            else:
                raise AssertionError("unexpected model " + model)
            worst = max(worst, math.hypot(u[0] - q[0], u[1] - q[1]))
        assert worst <= c["tolerance_px"], ("cam%d %s: reprojection differs by %g px" % (i, model, worst))
        print("cam%d %s: max %.3g px over %d points" % (i, model, worst, len(c["points"])))


{"cameramodel": check_cameramodel, "ros": check_ros, "kalibr": check_kalibr}[mode]()

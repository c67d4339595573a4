// OpenCV's 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6) fitted to decal's native distortion,
// with the same K, so that cv::undistort / cv::initUndistortRectifyMap / cv::projectPoints
// reproduce the calibration (the YAML's distortion_coefficients).
//
// Samples: a 41x41 grid over the bounding box of all detected corners, kept inside their
// convex hull, plus the hull's vertices (the observed region; nothing is claimed outside
// it). Each sample pixel q gives its ray x = unproject(q) through the native model
// (x = (X/Z, Y/Z)); the fit minimises, over the 21x21 sub-grid and the hull's vertices,
//     sum |K0 * opencv8(x; c) - q|^2      (pixels)
// over c by Levenberg-Marquardt from the linear solution for k1 k2 p1 p2 k3, where K0 is K
// WITHOUT its skew K(0,1): OpenCV's projectPoints / undistortPoints / initUndistortRectifyMap
// read fx, fy, cx, cy only and ignore the skew of camera_matrix, so this is what an OpenCV
// program gets from the YAML. Reported: RMS and max of |K0 * opencv8(x; c) - q| over the
// samples (they include the dropped skew, ~|skew| * |y_d|, e.g. 0.07 px on Zhang's data).
// Copied, not fitted, when the native model is opencv8, or poly-r2 / poly-r2-r4 in the
// Normalized domain with centre 0 (OpenCV's k1, k2 are the same numbers; exact when the
// skew is 0).
#pragma once
#include <vector>

#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct OpenCVFit {
  std::vector<double> coeffs = std::vector<double>(8, 0.0);  // k1 k2 p1 p2 k3 k4 k5 k6
  double rms_px = 0, max_px = 0;
  int samples = 0;
  bool exact = false;  // copied, not fitted
};

struct FitSample {
  cv::Point2d pixel;  // q
  cv::Point2d ray;    // x = unproject(q)
};

// The sample pixels of the observed region and their rays (samples whose unprojection
// fails are left out); `stride` > 1 takes every stride-th grid line (the hull's vertices
// always).
std::vector<FitSample> opencv_fit_samples(const Calibration& cal, const Observations& obs, int stride = 1);

// Throws NumericalError when no sample is usable.
OpenCVFit fit_opencv8(const Calibration& cal, const Observations& obs);

}  // namespace decal

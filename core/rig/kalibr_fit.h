// Kalibr's camera model of one decal camera (the models and parameter orders of Kalibr's
// camchain.yaml, as its wiki "Supported models" and aslam_cameras define them):
//
//   pinhole + radtan       q = K (x_d), x_d = x (1 + k1 r^2 + k2 r^4) + tangential (p1 p2),
//                          x = X/Z: OpenCV's formula with k3..k6 = 0; coeffs [k1 k2 r1 r2] = [k1 k2 p1 p2]
//   pinhole + equidistant  theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8):
//                          cv::fisheye's law; coeffs [k1 k2 k3 k4]
//   ds + none              double sphere, intrinsics [xi alpha fu fv pu pv]
//   eucm + none            enhanced unified, intrinsics [alpha beta fu fv pu pv]
// with K = [fu 0 pu; 0 fv pv; 0 0 1] (no skew in any Kalibr model).
//
// Exact (the same projection, the same numbers): kannala-brandt -> pinhole-equidistant,
// double-sphere -> ds, eucm -> eucm, and a model whose OpenCV-8 form (opencv8, or poly-r2 /
// poly-r2-r4 in normalized coordinates about 0) has k3..k6 = 0 -> pinhole-radtan; no
// distortion -> pinhole-radtan with zeros; all without skew.
// Anything else (the decoupled method's pixel-domain models, opencv8 with k3..k6, a skew) has
// no Kalibr equivalent: pinhole-radtan and pinhole-equidistant (fu fv pu pv and the four
// coefficients) are each fitted to decal's projection by Levenberg-Marquardt over the
// observed region's samples (core/calibrate/opencv_fit.h: pixel q, ray x = X/Z), started from
// decal's K and the linear least-squares coefficients, and the one with the lower RMS of
// |K kalibr(x) - q| is kept, with its RMS and max over every sample.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct KalibrCamera {
  std::string camera_model;              // "pinhole" | "ds" | "eucm"
  std::vector<double> intrinsics;        // in Kalibr's order (see above)
  std::string distortion_model;          // "radtan" | "equidistant" | "none"
  std::vector<double> distortion_coeffs;
  bool exact = false;
  // Fitted: over the observed region, px; and why no exact model exists.
  double fit_rms_px = 0, fit_max_px = 0;
  int fit_samples = 0;
  std::string why_fitted;
};

// The exact Kalibr model, or nullopt (with the reason in *why when given).
std::optional<KalibrCamera> exact_kalibr_camera(const Calibration& cal, std::string* why = nullptr);

// exact_kalibr_camera, else the best fit as above. Throws NumericalError when no fit is
// possible (no observed sample unprojects, or neither law holds the region).
KalibrCamera kalibr_camera(const Calibration& cal, const Observations& obs);

// Pixel of a camera-frame point through a KalibrCamera (the formulas above, for tests and
// the fit's figures); nullopt where the model does not project it.
std::optional<cv::Point2d> kalibr_project(const KalibrCamera& cam, const cv::Vec3d& X);

}  // namespace decal

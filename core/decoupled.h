// The decoupled calibration (`--method decoupled`, the default; Ricolfe-Viala 2013 §III,
// issue 5): the distortion is estimated and removed BEFORE any pin-hole model is fitted.
//
//  1. correction q_d -> q_o: "projective" (core/correction_projective.h: division map with a
//     centre + one homography per view, q_o = H_v p exactly) or "paper"
//     (core/correction_paper.h: CAI held, J = J_CR + J_ST + J_VP + J_HL + J_FL).
//  2. distortion model fit q_d -> q_o (core/distortion_fit.h), the --model family, Pixel
//     domain, centre from the projective correction (radial families may move it; for
//     "rational" the centre is a gauge and stays).
//  3. Zhang's pin-hole (core/zhang.h closed form) from the board points to q_o with no
//     distortion, zero skew, then LM on q_o alone (pin-hole only, core/refine_lm.h).
//  4. --refine: joint LM of K, poses and the distortion model (with its centre for the
//     radial families) on the detected points (eq. 36). For "rational" the map is held as
//     fitted and only K and the poses are refined through it: A's centre, linear and
//     projective parts are gauges of K and the poses, and its quadratic terms alias with a
//     common camera rotation at second order (the principal point drifts by pixels).
//  5. reprojection error eq. 36: q_d - D(K [R t] p), per view and overall.
//  6. OpenCV 8-coefficient model fitted to the native one (core/opencv_fit.h).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibration.h"
#include "core/observations.h"
#include "core/pipeline.h"

namespace decal {

// The model used when --model is not given (chosen by the accuracy table, README).
std::string default_decoupled_model();

struct DecoupledExtras {            // what the Calibration does not hold, for reports/tests
  Observations corrected;           // q_o from step 1
  std::shared_ptr<DistortionModel> correction_model;  // step 1's map (projective only)
  double fit_rms_px = 0, fit_max_px = 0;               // step 2, distorted side
  double pinhole_rms_px = 0;        // step 3: Zhang + LM on q_o
  std::vector<std::string> warnings;
};

// Throws InputError (unknown model / correction), NumericalError (degenerate views, the
// fit folds inside the observed region, no convergence).
Calibration calibrate_decoupled(const Board& board, const Observations& obs, cv::Size image_size,
                                const CalibrateOptions& options, DecoupledExtras* extras = nullptr);

}  // namespace decal

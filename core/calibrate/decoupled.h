// The decoupled calibration (`--method decoupled`, the default; Ricolfe-Viala 2013 §III,
// issue 5): the distortion is estimated and removed BEFORE any pin-hole model is fitted.
//
//  1. correction q_d -> q_o: "projective" (core/correction/projective.h: division map with a
//     centre + one homography per view, q_o = H_v p exactly) or "paper"
//     (core/correction/paper.h: CAI held, J = J_CR + J_ST + J_VP + J_HL + J_FL).
//  2. distortion model fit q_d -> q_o (core/solve/distortion_fit.h), the --model family, Pixel
//     domain, centre from the projective correction (radial families may move it; for
//     "rational" the centre is a gauge and stays).
//  3. Zhang's pin-hole (core/pinhole/zhang.h closed form) from the board points to q_o with no
//     distortion, zero skew, then LM on q_o alone (pin-hole only, core/solve/refine_lm.h).
//  4. --refine: joint LM of K, poses and the distortion model (with its centre for the
//     radial families) on the detected points (eq. 36). For "rational" the map is held as
//     fitted and only K and the poses are refined through it: A's centre, linear and
//     projective parts are gauges of K and the poses, and its quadratic terms alias with a
//     common camera rotation at second order (the principal point drifts by pixels).
//  5. reprojection error eq. 36: q_d - D(K [R t] p), per view and overall.
//  6. OpenCV 8-coefficient model fitted to the native one (core/calibrate/opencv_fit.h).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"
#include "core/calibrate/calibrate.h"

namespace decal {

// The model used when --model is not given: "division" with the number of coefficients
// (1-3) the projective correction's BIC keeps. Chosen by the accuracy table (issue 5):
// on stereographic f = 750 / 250 and equisolid f = 320 simulations and on the real
// fisheye sample (samples/fisheye-jy: RMS 0.248 px division, 0.315 rational, 0.70
// poly-r2-r4, poly-r-r2 not even valid) it is the most accurate family; the rational
// map only holds one radial coefficient (its radially symmetric members are the
// 1-coefficient division maps), so it misfits equisolid (test error 0.40 vs 0.02 px).
//
// --refine: on by default (CalibrateOptions::refine = true). In the table it lowers
// |df|, |dc| and the pose error on every stereographic row (f = 250, sigma = 0.1:
// pose 0.215 -> 0.101 mm; f = 750, sigma = 1: 40 -> 6 mm, where the 8-dof homographies of
// the correction leave the centre and lambda poorly determined) and the pose error on the
// equisolid row (0.336 -> 0.170 mm).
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

// The calibration pipelines behind "decal calibrate" (DESIGN.md "Data flow").
#pragma once
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct CalibrateOptions {
  std::string method = "decoupled";      // decoupled | zhang
  std::string correction = "projective"; // projective | paper (decoupled only)
  std::string model;                     // empty: the method's default model
  bool refine = true;                    // decoupled: final joint refinement (on: issue 5 table)
  double cai_deg = 25.0;                 // paper correction: central-area incidence
  std::optional<double> focal_px;        // known focal length, if given
  double focal_weight = 0.0;             // projective correction: J_FL regulariser weight (0 = off)
  bool reject_outliers = true;
  bool quiet = false;                    // no progress on stderr
  bool fit_opencv8 = true;               // fill Calibration::opencv8 (calibrate() does it once, at the end)
  bool board_warp = false;               // refine the board's bow (core/board_warp.h) in the final LM
};

// Runs the chosen method. Fills K, distortion, poses, per-view and overall RMS,
// opencv8 + fit figures, correction stats. Throws NumericalError (degenerate views, no
// convergence) or InputError (bad option combination).
Calibration calibrate(const Board& board, const Observations& obs, cv::Size image_size,
                      const CalibrateOptions& options);

// Reprojection of test views: each pose by PnP with the intrinsics fixed; returns the
// RMS over all test corners (px).
double test_reprojection_rms(const Calibration& cal, const Board& board, const Observations& test);

}  // namespace decal

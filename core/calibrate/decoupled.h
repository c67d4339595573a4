// The decoupled calibration (`--method decoupled`, the default; Ricolfe-Viala 2013 §III):
// the distortion is estimated and removed BEFORE any pin-hole model is fitted.
//
//  1. correction q_d -> q_o: "projective" (core/correction/projective.h: division map with a
//     centre + one homography per view, q_o = H_v p exactly) or "paper"
//     (core/correction/paper.h: CAI held, J = J_CR + J_ST + J_VP + J_HL + J_FL).
//  2. distortion model fit q_d -> q_o (core/solve/distortion_fit.h), the --model family, Pixel
//     domain, centre from the projective correction (moved by the fit where the registry says
//     the family's centre is free; held where it is a gauge of the map).
//  3. Zhang's pin-hole (core/pinhole/zhang.h closed form) from the board points to q_o with no
//     distortion, zero skew, then LM on q_o alone (pin-hole only, core/solve/refine_lm.h).
//  4. --refine: joint LM of K, poses and the distortion model (with its centre where it is
//     free) on the detected points (eq. 36). A family whose parameters alias with K and a
//     common rotation of the poses (registry: refine_jointly false) is held as fitted and only
//     K and the poses are refined through it.
//  5. reprojection error eq. 36: q_d - D(K [R t] p), per view and overall.
// calibrate() (core/calibrate/calibrate.h) then fits the OpenCV 8 coefficients once.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/calibrate/options.h"
#include "core/observations.h"

namespace decal {

struct DecoupledExtras {            // what the Calibration does not hold, for reports/tests
  Observations corrected;           // q_o from step 1
  std::shared_ptr<DistortionModel> correction_model;  // step 1's map (projective only)
  double fit_rms_px = 0, fit_max_px = 0;               // step 2, distorted side
  double pinhole_rms_px = 0;        // step 3: Zhang + LM on q_o
  std::vector<std::string> warnings;
};

// Steps 1-3, which do not depend on the bow (options.board_warp): --model auto's screening
// solves each fold with and without it from one start. `options`: what it was made with.
struct DecoupledStart {
  CalibrateOptions options;
  Calibration cal;                  // the correction's stats, the pin-hole LM's iterations
  DecoupledExtras extras;
  Observations used;                // obs without the corners the correction could not place
  cv::Matx33d K;
  std::vector<Pose> poses;
  std::shared_ptr<DistortionModel> model;  // step 2's fit (copied by every finish)
  // Whether a solve with options `o` may start here: every field but the bow's the same.
  bool serves(const CalibrateOptions& o) const;
};
DecoupledStart decoupled_start(const Board& board, const Observations& obs, cv::Size image_size,
                               const CalibrateOptions& options);
// Steps 4-5 from `start` (made for the same obs, and serving `options`).
Calibration decoupled_finish(const DecoupledStart& start, const Board& board, const Observations& obs,
                             cv::Size image_size, const CalibrateOptions& options, DecoupledExtras* extras = nullptr);

// The options are those validate_options accepts. Throws NumericalError (degenerate views, the
// fit folds inside the observed region, no convergence).
Calibration calibrate_decoupled(const Board& board, const Observations& obs, cv::Size image_size,
                                const CalibrateOptions& options, DecoupledExtras* extras = nullptr);

}  // namespace decal

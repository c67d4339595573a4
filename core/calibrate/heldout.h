// Held-out reprojection: how well a calibration predicts corners it was not fitted to
// (`--test-corners`, and each half's model on the other half in --cross-validate).
//
// Per test view, the intrinsics (and the board's bow) stay fixed and only the pose is fitted:
//   1. start: PnP on the corners' rays (Calibration::unproject_ray), turned so that the
//      view's mean ray is the optical axis, so that a board seen at or past 90 degrees off
//      the axis of a wide lens still sits in front of the pin-hole PnP; rays more than
//      kPnpMaxAngleDeg off the mean ray are left out of the start;
//   2. the pose refined on the reprojection error of every present corner (core/solve/refine_lm).
// Then the training's own outlier rule (core/calibrate/outliers.h: |e| > 5 sigma, sigma the
// MAD of the test residuals, each view keeping its best 6; poses fitted again on the inliers,
// up to twice). The threshold is the test residuals' own: a model that generalises badly
// raises every test residual and with it the threshold, so it is not hidden as "outliers",
// while a detector's isolated misses (a few px) are; the training's sigma would call a
// uniformly worse prediction outliers.
#pragma once
#include <vector>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/solve/refine_lm.h"
#include "core/observations.h"

namespace decal {

constexpr double kPnpMaxAngleDeg = 75.0;

struct HeldOut {
  double rms_px = 0;       // sqrt(sum |e|^2 / n) over the test corners within the threshold
  double rms_all_px = 0;   // ... over every present test corner
  int corners = 0;         // present test corners
  int outliers = 0;        // of them beyond the threshold (excluded from rms_px)
  std::vector<Pose> poses; // per test view, fitted on the inliers
  int inliers() const { return corners - outliers; }
};

// Throws NumericalError naming the view when a test view cannot be placed (fewer than 4
// corners unproject, PnP fails, a corner does not project), InputError without test corners.
HeldOut heldout_reprojection(const Calibration& cal, const Board& board, const Observations& test);

// The start pose of one view (board -> camera) from its present corners' rays, the model
// fixed: the rays turned so that their mean is the optical axis, those within
// kPnpMaxAngleDeg of it to cv::solvePnP (IPPE, else iterative), and back. Rays at and past
// 90 degrees off the camera's axis count. NumericalError when fewer than 4 corners serve.
Pose pnp_on_rays(const Calibration& cal, const Board& board, const View& view);
// That pose refined on the view's corners with the intrinsics and the bow fixed (`lm`: the
// iteration cap and tolerances; its other fields are set here).
Pose fit_view_pose(const Calibration& cal, const Board& board, const Observations& obs, const View& view,
                   const LmOptions& lm = {});

}  // namespace decal

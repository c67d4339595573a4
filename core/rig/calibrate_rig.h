// The calibration behind "decal calibrate --camera ... --camera ...": each camera alone as
// calibrate() does it (or its intrinsics loaded, --fix-intrinsics), the extrinsics started
// from the frames the cameras share (core/rig/rig_start.h), then one joint least squares over
// everything with outlier rejection across cameras (core/rig/rig_solve.h).
#pragma once
#include <optional>
#include <vector>

#include "core/board.h"
#include "core/calibrate/options.h"
#include "core/camera/calibration.h"
#include "core/rig/rig.h"
#include "core/rig/rig_frames.h"

namespace decal {

struct RigStart;

struct RigCalibrateOptions {
  std::vector<CalibrateOptions> cameras;          // per camera
  std::vector<cv::Size> image_sizes;              // per camera
  std::vector<std::optional<Calibration>> fixed;  // per camera: intrinsics held (empty: none)
  int reference = 0;
  bool reject_outliers = true;
  // Benchmarks against the truth: the joint solve starts from these extrinsics and board
  // poses instead of rig_start's (null: rig_start).
  const RigStart* start = nullptr;
};

// A camera needs this many views of its own to be calibrated alone.
constexpr int kMinRigCameraViews = 3;

// Throws InputError for a camera with too few views, a fixed calibration of another image
// size, a camera joined to no other (naming it and its frames); NumericalError as calibrate().
Rig calibrate_rig(const Board& board, const RigViews& views, const RigCalibrateOptions& options);

// --cross-validate: the rigs of the frames at even and at odd positions, each scored by the
// epipolar error (core/rig/epipolar.h) on the other half, and the two rigs' difference (the
// non-reference camera where they differ most: rotation angle, translation distance).
Rig::CrossValidation cross_validate_rig(const Board& board, const RigViews& views, const RigCalibrateOptions& options);

}  // namespace decal

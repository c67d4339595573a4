// The calibration behind "decal calibrate": the method dispatch, outlier rejection around
// either method, and what every method shares (image names, OpenCV fit, timing).
#pragma once
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/calibrate/options.h"
#include "core/observations.h"

namespace decal {

// Runs the chosen method. Fills K, distortion, poses, per-view and overall RMS,
// opencv8 + fit figures, correction stats and the warnings for the caller to show. Throws
// NumericalError (degenerate views, no convergence) or InputError (validate_options).
Calibration calibrate(const Board& board, const Observations& obs, cv::Size image_size,
                      const CalibrateOptions& options);

}  // namespace decal

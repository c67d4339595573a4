// Whether a calibration follows its corners: garbage with exit 0 is the worst outcome a
// production line can get. The corners' own noise is estimated without any camera model:
// every complete 4x4 patch of corners is fitted by a cubic map (board offsets -> pixels, 10
// coefficients per axis from 16 points), and the residuals of the patches give the detection
// noise (a smooth lens is cubic across one patch to far below the noise). A calibration whose residuals are many times that
// noise does not follow the corners: the model cannot represent the lens, or the fit is lost.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct CornerNoise {
  double sigma_px = 0;  // per-axis standard deviation of the detected corners
  int patches = 0;      // 3x3 patches it was estimated from
};

// nullopt when fewer than 20 complete 4x4 patches exist (too few to judge).
std::optional<CornerNoise> corner_noise(const Board& board, const Observations& obs);

// Throws NumericalError naming the model and the worst views when the median reprojection
// residual |e| exceeds max(kRmsPerNoise * sqrt(2 ln 2) * sigma, kMinRmsPx): the median |e| of a
// model that follows the corners is sqrt(2 ln 2) sigma (two axes) plus what the model misses;
// the median, unlike the RMS, is not raised by a few gross outliers.
constexpr double kRmsPerNoise = 6.0;
constexpr double kMinRmsPx = 0.5;
void refuse_unfollowed(const Calibration& cal, const Board& board, const Observations& obs);

}  // namespace decal

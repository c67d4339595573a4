// Fitting a Pixel-domain distortion model to point pairs q_d (detected) -> q_o (corrected),
// step 2 of the decoupled method (Ricolfe-Viala 2013 §III-H).
//
// rational (Claus-Fitzgibbon, eq. 29-35):
//   1. closed form: with x = (q_d - c)/L and y = (q_o - c)/L Hartley-normalised (each set
//      translated to its centroid and scaled to RMS radius sqrt 2), eq. 33 gives two rows
//      per point of W a = 0 (eq. 34); a = the right singular vector of the smallest
//      singular value of W, mapped back through the normalisations, scaled to a36 = 1.
//   2. LM on eq. 35 (the undistorted-side error q_o - U(q_d)) over the 17 entries other
//      than a36 (scale gauge). The centre c is a gauge of A (chi(x - c) is linear in
//      chi(x)), so it is not a free parameter: it stays where the caller put it (decal:
//      the projective correction's centre, where that correction is the identity to first
//      order).
//   3. LM on the distorted-side error q_d - D(q_o) (maximum likelihood for detection
//      noise, and the error eq. 36 measures).
//   Fold check: the fit is refused (NumericalError) when its valid disc (rational.h) does
//   not contain every observed q_d, i.e. the map folds inside the observed region; a
//   warning is returned when the disc does not cover the whole image.
// division / poly-* / any other model: LM on the distorted-side error
//   from the given start (optionally with the centre free: these families are radial, so
//   their centre is identifiable).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera/model.h"
#include "core/camera/rational.h"

namespace decal {

struct DistortionFitOptions {
  bool fit_centre = false;  // radial families only (the rational centre is a gauge)
  std::vector<int> fixed_params;  // indices into params() kept at the start's values
  int max_iterations = 100;
};

struct DistortionFitResult {
  std::shared_ptr<DistortionModel> model;
  double rms_px = 0, max_px = 0;  // |q_d - distort(q_o)| over the pairs
  std::string warning;            // non-empty: e.g. the valid region misses image corners
};

// Step 1 above. Throws NumericalError with fewer than 9 pairs.
RationalModel::MatrixA rational_closed_form(const std::vector<cv::Point2d>& q_d, const std::vector<cv::Point2d>& q_o,
                                            const cv::Point2d& centre);

// Fits `start` (its name, centre and parameters are the start) to the pairs. For
// "rational" the start's parameters are ignored (closed form). Throws NumericalError
// when the fit fails or folds inside the observed region.
DistortionFitResult fit_distortion(const DistortionModel& start, const std::vector<cv::Point2d>& q_d,
                                   const std::vector<cv::Point2d>& q_o, cv::Size image_size,
                                   const DistortionFitOptions& options = {});

// Step 3 alone (LM on the distorted-side error from m's current parameters, the
// options' fixed_params kept, the centre free if fit_centre), in place; no fold check.
DistortionFitResult fit_distortion_lm(DistortionModel& m, const std::vector<cv::Point2d>& q_d,
                                      const std::vector<cv::Point2d>& q_o, const DistortionFitOptions& options = {});

// |q_d - distort(q_o)| statistics; nullopt-free: unprojectable pairs count as failures
// (returned in `failures`).
void distorted_side_errors(const DistortionModel& m, const std::vector<cv::Point2d>& q_d,
                           const std::vector<cv::Point2d>& q_o, double& rms, double& max, int& failures);

}  // namespace decal

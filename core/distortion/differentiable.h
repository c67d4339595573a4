// Optional interface of a distortion model that the Levenberg-Marquardt refinement
// (core/refine_lm.h) can optimise: distort() together with its analytic Jacobians.
//
// A model implementing it derives from both DistortionModel and DifferentiableDistortion;
// refine_lm finds it with dynamic_cast. The Jacobians are of distort(in) in the model's
// own domain (Normalized or Pixel coordinates), with respect to
//   d_out_d_in      2x2   the ideal point `in`
//   d_out_d_params  2xN   the parameters, in the order of params() (N = params().size())
//   d_out_d_centre  2x2   the distortion centre (only for models with has_centre())
// Null pointers skip that Jacobian. Returns std::nullopt outside the valid domain (and
// then writes nothing).
#pragma once
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace decal {

using Matrix2Xd = Eigen::Matrix<double, 2, Eigen::Dynamic>;

class DifferentiableDistortion {
 public:
  virtual ~DifferentiableDistortion() = default;
  virtual std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in,
                                                            Eigen::Matrix2d* d_out_d_in,
                                                            Matrix2Xd* d_out_d_params,
                                                            Eigen::Matrix2d* d_out_d_centre = nullptr) const = 0;
};

}  // namespace decal

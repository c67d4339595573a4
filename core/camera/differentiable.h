// Optional interface of a distortion model that the Levenberg-Marquardt refinement
// (core/solve/refine_lm.h) can optimise: distort() together with its analytic Jacobians.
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

// Most parameters of any model (rational: 18). Jacobians w.r.t. the parameters are 2 x N
// with N <= this, stored inline: no heap allocation per point in the optimisers' loops.
constexpr int kMaxDistortionParams = 18;
using Matrix2Xd = Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::ColMajor, 2, kMaxDistortionParams>;

class DifferentiableDistortion {
 public:
  virtual ~DifferentiableDistortion() = default;
  virtual std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in,
                                                            Eigen::Matrix2d* d_out_d_in,
                                                            Matrix2Xd* d_out_d_params,
                                                            Eigen::Matrix2d* d_out_d_centre = nullptr) const = 0;
  // The same, told a point `near` expected close to the result (e.g. the detected corner
  // whose predicted ideal position is `in`): a model that inverts iteratively starts there.
  // The default ignores it.
  virtual std::optional<cv::Point2d> distort_with_jacobians_near(const cv::Point2d& in, const cv::Point2d& near,
                                                                 Eigen::Matrix2d* d_out_d_in,
                                                                 Matrix2Xd* d_out_d_params,
                                                                 Eigen::Matrix2d* d_out_d_centre) const {
    (void)near;
    return distort_with_jacobians(in, d_out_d_in, d_out_d_params, d_out_d_centre);
  }
  // Normalized-domain models: project_ray (core/camera/model.h) with its Jacobians, w.r.t.
  // the direction X (2x3) and the parameters (2xN). The default goes through x = X/Z and
  // distort_with_jacobians (Z > 0); models that see past 90 degrees override it.
  virtual std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                Matrix2Xd* d_out_d_params) const {
    if (!(X[2] > 0)) return std::nullopt;
    const double iz = 1.0 / X[2];
    Eigen::Matrix2d din;
    const auto m = distort_with_jacobians({X[0] * iz, X[1] * iz}, d_out_d_X ? &din : nullptr, d_out_d_params);
    if (m && d_out_d_X) {
      Eigen::Matrix<double, 2, 3> dx_dX;
      dx_dX << iz, 0, -X[0] * iz * iz, 0, iz, -X[1] * iz * iz;
      *d_out_d_X = din * dx_dX;
    }
    return m;
  }
};

// For a model whose exact direction is undistort U(q_d; p, c): the Jacobians of
// distort(in) = q_d with U(q_d, p, c) = in, by the implicit function theorem:
//   dq_d/din = Ju^-1,  dq_d/dp = -Ju^-1 dU/dp,  dq_d/dc = -Ju^-1 dU/dc,
// given Ju = dU/dq_d, Jp = dU/dp, Jc = dU/dc at q_d. Null outputs are skipped.
inline void distort_jacobians_from_undistort(const Eigen::Matrix2d& Ju, const Matrix2Xd& Jp,
                                             const Eigen::Matrix2d& Jc, Eigen::Matrix2d* d_out_d_in,
                                             Matrix2Xd* d_out_d_params, Eigen::Matrix2d* d_out_d_centre) {
  const Eigen::Matrix2d Ji = Ju.inverse();
  if (d_out_d_in) *d_out_d_in = Ji;
  if (d_out_d_params) *d_out_d_params = -Ji * Jp;
  if (d_out_d_centre) *d_out_d_centre = -Ji * Jc;
}

}  // namespace decal

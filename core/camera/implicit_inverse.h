// The base of a distortion model whose exact direction is undistort, U(q_d; p, c) = q_o
// (division, rational): distort is its inverse, found by the model's own iteration (Newton),
// and the Jacobians of distort come from those of undistort by the implicit function theorem.
// With q_d = distort(in), i.e. U(q_d, p, c) = in, and Ju = dU/dq_d, Jp = dU/dp, Jc = dU/dc at q_d:
//   dq_d/din = Ju^-1,  dq_d/dp = -Ju^-1 Jp,  dq_d/dc = -Ju^-1 Jc.
#pragma once
#include <optional>

#include <Eigen/Core>
#include <Eigen/LU>
#include <opencv2/core.hpp>

#include "core/camera/model.h"

namespace decal {

// The implicit-function-theorem step above; null outputs are skipped.
inline void distort_jacobians_from_undistort(const Eigen::Matrix2d& Ju, const Matrix2Xd& Jp,
                                             const Eigen::Matrix2d& Jc, Eigen::Matrix2d* d_out_d_in,
                                             Matrix2Xd* d_out_d_params, Eigen::Matrix2d* d_out_d_centre) {
  const Eigen::Matrix2d Ji = Ju.inverse();
  if (d_out_d_in) *d_out_d_in = Ji;
  if (d_out_d_params) *d_out_d_params = -Ji * Jp;
  if (d_out_d_centre) *d_out_d_centre = -Ji * Jc;
}

class ImplicitInverseModel : public DistortionModel {
 public:
  // undistort with its Jacobians: q_o w.r.t. q_d (2x2), the parameters (2xN) and the centre
  // (2x2). Null pointers skip a Jacobian. nullopt outside the valid region.
  virtual std::optional<cv::Point2d> undistort_with_jacobians(const cv::Point2d& q_d, Eigen::Matrix2d* d_qo_d_qd,
                                                              Matrix2Xd* d_qo_d_params,
                                                              Eigen::Matrix2d* d_qo_d_centre) const = 0;
  // distort(in), then the Jacobians above at the result.
  std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params,
                                                    Eigen::Matrix2d* d_out_d_centre = nullptr) const override {
    const auto qd = distort(in);
    if (!qd) return std::nullopt;
    return with_distort_jacobians(*qd, d_out_d_in, d_out_d_params, d_out_d_centre);
  }

 protected:
  // qd (a distorted point already found) with the distort Jacobians requested; nullopt when
  // undistort has none there.
  std::optional<cv::Point2d> with_distort_jacobians(const cv::Point2d& qd, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params, Eigen::Matrix2d* d_out_d_centre) const {
    if (!d_out_d_in && !d_out_d_params && !d_out_d_centre) return qd;
    Eigen::Matrix2d Ju, Jc;
    Matrix2Xd Jp;
    if (!undistort_with_jacobians(qd, &Ju, &Jp, &Jc)) return std::nullopt;
    distort_jacobians_from_undistort(Ju, Jp, Jc, d_out_d_in, d_out_d_params, d_out_d_centre);
    return qd;
  }
};

}  // namespace decal

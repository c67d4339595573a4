// The base of a camera model defined on rays (core/camera/model.h): it implements
// project_ray_with_jacobians and unproject_ray, and gets distort, undistort and
// distort_with_jacobians on X/Z (z > 0) from them: x = (x, y) is the ray (x, y, 1).
// Normalized domain, no centre, sees past 90 degrees.
#pragma once
#include "core/camera/model.h"

namespace decal {

class RayModel : public DistortionModel {
 public:
  bool has_centre() const override { return false; }
  bool sees_past_90() const override { return true; }
  std::optional<cv::Point2d> project_ray(const cv::Vec3d& X) const override {
    return project_ray_with_jacobians(Eigen::Vector3d(X[0], X[1], X[2]), nullptr, nullptr);
  }

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override {
    return project_ray_with_jacobians(Eigen::Vector3d(ideal.x, ideal.y, 1.0), nullptr, nullptr);
  }
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override {
    const auto X = unproject_ray(distorted);
    if (!X || !((*X)[2] > 0)) return std::nullopt;
    return cv::Point2d((*X)[0] / (*X)[2], (*X)[1] / (*X)[2]);
  }
  // d_out_d_centre is zero (no centre).
  std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params,
                                                    Eigen::Matrix2d* d_out_d_centre) const override {
    // X = (x, y, 1): dX/d(x, y) picks the first two columns
    Eigen::Matrix<double, 2, 3> Jx;
    const auto m = project_ray_with_jacobians(Eigen::Vector3d(in.x, in.y, 1.0), d_out_d_in ? &Jx : nullptr, d_out_d_params);
    if (!m) return std::nullopt;
    if (d_out_d_in) *d_out_d_in = Jx.leftCols<2>();
    if (d_out_d_centre) d_out_d_centre->setZero();
    return m;
  }
};

}  // namespace decal

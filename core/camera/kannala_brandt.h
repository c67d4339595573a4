// Kannala-Brandt fisheye distortion with 4 coefficients: OpenCV's cv::fisheye law.
//
// Normalized domain only, no centre (x = (X/Z, Y/Z); q = K * distort(x)):
//   r = |x|,  theta = atan(r),
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//   x_d = x theta_d / r          (x_d = x at r = 0)
// exactly cv::fisheye::projectPoints' formula (with OpenCV's alpha = skew / fx, the same
// K then reproduces it). At k = 0 the map is the equidistant law theta_d = theta, not the
// identity.
//
// On rays (core/camera/model.h) the same law with theta = atan2(sqrt(X^2 + Y^2), Z), so a
// direction at or past 90 degrees off the axis projects too: m = (X, Y) theta_d / sqrt(X^2 + Y^2).
//
// Valid domain: theta in [0, theta_max), where theta_max is the first angle at which
// dtheta_d/dtheta = 1 + 3 k1 theta^2 + ... + 9 k4 theta^8 reaches 0, or pi when it stays
// positive up to there. distort() and undistort() take normalized coordinates X/Z, so they hold
// theta < pi/2 only; project_ray() and unproject_ray() hold the whole domain.
//
// distort() and project_ray() are exact. The inverse solves theta_d(theta) = |x_d| by Newton's
// method kept inside a bracket of [0, theta_max) (bisection when a step leaves it), to
// |dtheta| <= 1e-14; next to the fold, where dtheta_d/dtheta -> 0 leaves the step at the rounding
// of theta_d divided by it, to |theta_d(theta) - rho| <= 1e-14 rho instead, so that every rho below
// theta_d(theta_max) has its theta; then x = x_d tan(theta) / |x_d|, or the ray
// (sin(theta) x_d / |x_d|, cos(theta)).
#pragma once
#include <cmath>

#include "core/camera/model.h"

namespace decal {

class KannalaBrandtModel : public DistortionModel {
 public:
  KannalaBrandtModel() : k_(4, 0.0) {}
  std::string name() const override { return "kannala-brandt"; }
  std::vector<std::string> param_names() const override { return {"k1", "k2", "k3", "k4"}; }
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<KannalaBrandtModel>(*this); }
  std::vector<double> params() const override { return k_; }
  void set_params(const std::vector<double>& p) override;
  bool has_centre() const override { return false; }
  std::optional<std::vector<double>> fisheye_equivalent() const override { return k_; }

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override;
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override;
  bool sees_past_90() const override { return true; }
  std::optional<cv::Point2d> project_ray(const cv::Vec3d& X) const override;
  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& m) const override;
  std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                        Matrix2Xd* d_out_d_params) const override;
  // d_out_d_params is 2x4; d_out_d_centre is zero (no centre).
  std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params,
                                                    Eigen::Matrix2d* d_out_d_centre) const override;

  // The bound of the valid domain (radians, <= pi) and theta_d there.
  double theta_max() const { return theta_max_; }
  double theta_d(double theta) const;
  double d_theta_d(double theta) const;  // dtheta_d / dtheta

 private:
  std::vector<double> k_;  // k1 k2 k3 k4
  double theta_max_ = M_PI;
  // theta in [0, theta_max) with theta_d(theta) = rho (rho > 0), or nullopt.
  std::optional<double> theta_of(double rho) const;
};

}  // namespace decal

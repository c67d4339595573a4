// The enhanced unified camera model, EUCM (Khomenko, Maurin, Jouvet 2016), a camera model on rays.
//
// Normalized domain only, no centre; parameters alpha, beta. A camera-frame direction
// X = (x, y, z) (any length) projects to the distorted normalized point m, q = K m:
//   d = sqrt(beta (x^2 + y^2) + z^2),  m = (x, y) / (alpha d + (1 - alpha) z)
// (the unified model's sphere made an ellipsoid by beta). At alpha = 0 it is the pin-hole; near
// the axis m = (x, y) / z for any alpha, beta.
//
// Valid domain (the paper's, as basalt's ExtendedUnifiedCamera):
//   parameters  alpha in [0, 1], beta > 0 (outside them every map returns nullopt);
//   projection  z > -w d, w = alpha / (1 - alpha) for alpha <= 0.5, else (1 - alpha) / alpha
//               (for alpha > 0.5 the law folds back beyond it);
//   unprojection r^2 = |m|^2 < 1 / ((2 alpha - 1) beta) when alpha > 0.5 (every m otherwise).
// Both directions are closed form; each refuses what the other cannot give back.
// distort()/undistort() are the same map on X/Z (z > 0 only).
//
// Default parameters alpha = 0.5, beta = 1: 2 tan(theta / 2), a wide law that holds every ray but
// the one straight behind (the start basalt uses too), not the pin-hole.
#pragma once
#include "core/camera/ray_model.h"

namespace decal {

class EucmModel : public RayModel {
 public:
  std::string name() const override { return "eucm"; }
  std::vector<std::string> param_names() const override { return {"alpha", "beta"}; }
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<EucmModel>(*this); }
  std::vector<double> params() const override { return {alpha_, beta_}; }
  void set_params(const std::vector<double>& p) override;  // any finite values (see the domain above)

  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& m) const override;
  // d_out_d_params is 2x2 (alpha, beta).
  std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                        Matrix2Xd* d_out_d_params) const override;

  // The projection's bound: rays X with z > -w d.
  double w() const { return alpha_ <= 0.5 ? alpha_ / (1 - alpha_) : (1 - alpha_) / alpha_; }

 private:
  double alpha_ = 0.5, beta_ = 1.0;
  bool params_in_range() const;
};

}  // namespace decal

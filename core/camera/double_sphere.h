// The double-sphere fisheye model (Usenko, Demmel, Cremers 2018), a camera model on rays.
//
// Normalized domain only, no centre; parameters xi, alpha. A camera-frame direction X = (x, y, z)
// (any length) projects to the distorted normalized point m, q = K m:
//   d1 = |X|,  d2 = |(x, y, xi d1 + z)|,
//   m = (x, y) / (alpha d2 + (1 - alpha)(xi d1 + z))
// (a unit sphere, a second one shifted by xi, then a pin-hole shifted by alpha / (1 - alpha)).
// At xi = alpha = 0 it is the pin-hole; near the axis m = (x, y) / ((1 + xi) z).
//
// Valid domain (the paper's, as basalt's DoubleSphereCamera):
//   parameters  xi in [-1, 1], alpha in [0, 1] (outside them every map returns nullopt);
//   projection  z > -w2 d1, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1),
//               w1 = alpha / (1 - alpha) for alpha <= 0.5, else (1 - alpha) / alpha;
//               the rays within acos(-w2) of the axis, past 90 degrees when w2 > 0;
//               (a sufficient bound: the law itself folds a little further out);
//   unprojection r^2 = |m|^2 < 1 / (2 alpha - 1) when alpha > 0.5 (every m otherwise), and the
//               ray found inside the projection's bound (so the image ends at the projection of
//               its last ray, a little inside that radius).
// Both directions are closed form (unprojection: the paper's eq. 47); each refuses what the
// other cannot give back. distort()/undistort() are the same map on X/Z (z > 0 only).
//
// Default parameters xi = -0.2, alpha = 0.6, a typical wide lens's (the paper's fits are near
// them), not the pin-hole: where fits start. Not xi = 0: there the model aliases to first
// order (f, xi, alpha) ~ (f (1 + e), e, alpha + (2 alpha - 1) e), a saddle of most fits.
#pragma once
#include "core/camera/ray_model.h"

namespace decal {

class DoubleSphereModel : public RayModel {
 public:
  std::string name() const override { return "double-sphere"; }
  std::vector<std::string> param_names() const override { return {"xi", "alpha"}; }
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<DoubleSphereModel>(*this); }
  std::vector<double> params() const override { return {xi_, alpha_}; }
  void set_params(const std::vector<double>& p) override;  // any finite values (see the domain above)

  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& m) const override;
  // d_out_d_params is 2x2 (xi, alpha).
  std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                        Matrix2Xd* d_out_d_params) const override;

  // The projection's bound: rays X with z > -w2 |X| (radians off the axis: acos(-w2)).
  double w2() const;

 private:
  double xi_ = -0.2, alpha_ = 0.6;
  bool params_in_range() const;
};

}  // namespace decal

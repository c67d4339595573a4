// Kannala-Brandt on rays with decentring and thin-prism terms in the fisheye plane: a lens law
// that is not radial about one centre (a decentred or tilted element), past 90 degrees.
//
// Normalized domain, no centre; parameters k1 k2 k3 k4 p1 p2 s1 s2 s3 s4. A camera-frame
// direction X = (x, y, z) (any length) goes first through the Kannala-Brandt law on rays
// (core/camera/kannala_brandt.h):
//   theta = atan2(sqrt(x^2 + y^2), z),
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//   (a, b) = (x, y) theta_d / sqrt(x^2 + y^2),      rho^2 = a^2 + b^2 = theta_d^2,
// then through the decentring (Brown-Conrady's p1 p2) and thin-prism (s1..s4) terms, the same
// polynomials as OpenCV's calibrateCamera applies to the pin-hole plane, here applied to the
// fisheye plane (a, b) so that they hold at and past 90 degrees:
//   m = (a + 2 p1 a b + p2 (rho^2 + 2 a^2) + s1 rho^2 + s2 rho^4,
//        b + p1 (rho^2 + 2 b^2) + 2 p2 a b + s3 rho^2 + s4 rho^4),      q = K m.
// At p = s = 0 it is kannala-brandt exactly (and its cv::fisheye coefficients then).
// Reference: Kannala, Brandt, "A generic camera model and calibration method for conventional,
// wide-angle, and fish-eye lenses", PAMI 2006 (their model also adds non-radial terms to the
// radially symmetric fisheye law); Weng, Cohen, Herniou, PAMI 1992 (decentring and thin prism).
//
// Valid domain: the rays kannala-brandt holds (theta < theta_max, where theta_d stops
// increasing) at which the Jacobian of the non-radial step, det(dm/d(a, b)), stays above 1/4
// (the step stays near the identity, so the map is one-to-one where real lenses put it).
//
// project_ray is exact. unproject_ray inverts the non-radial step by Newton's method from m
// itself (to 1e-15 relative), then kannala-brandt's own inverse; it refuses a point whose
// solution leaves the domain above.
#pragma once
#include "core/camera/kannala_brandt.h"
#include "core/camera/ray_model.h"

namespace decal {

class KannalaBrandtPrismModel : public RayModel {
 public:
  KannalaBrandtPrismModel() : ps_(6, 0.0) {}
  std::string name() const override { return "kannala-brandt-prism"; }
  std::vector<std::string> param_names() const override {
    return {"k1", "k2", "k3", "k4", "p1", "p2", "s1", "s2", "s3", "s4"};
  }
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<KannalaBrandtPrismModel>(*this); }
  std::vector<double> params() const override;
  void set_params(const std::vector<double>& p) override;
  // cv::fisheye's coefficients when the non-radial terms are all 0.
  std::optional<std::vector<double>> fisheye_equivalent() const override;

  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& m) const override;
  // d_out_d_params is 2x10 in the order of param_names().
  std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                        Matrix2Xd* d_out_d_params) const override;

 private:
  KannalaBrandtModel kb_;
  std::vector<double> ps_;  // p1 p2 s1 s2 s3 s4
  // The non-radial step at (a, b), with its Jacobian w.r.t. (a, b) (2x2) and, when asked, w.r.t.
  // p1 p2 s1..s4 (2x6).
  cv::Point2d step(const cv::Point2d& ab, Eigen::Matrix2d* d_m_d_ab, Eigen::Matrix<double, 2, 6>* d_m_d_ps) const;
};

}  // namespace decal

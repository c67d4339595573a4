// Fitzgibbon's division model (A. Fitzgibbon, "Simultaneous linear estimation of multiple
// view geometry and lens distortion", CVPR 2001), with a distortion centre c and 1 to 3
// coefficients. Registered as "division"; the default instance has two (lambda1, lambda2),
// and set_params with 1, 2 or 3 values sets that many (the YAML keeps the count). One
// coefficient is Fitzgibbon's model; the third is an extension for lenses no 2-term
// family represents (equisolid, equidistant), chosen by the projective correction's BIC.
//
//   undistort (exact):  q_o = c + (q_d - c) / D(s),   D(s) = 1 + l1 s + l2 s^2 [+ l3 s^3],
//                       s = |q_d - c|^2 / L^2
//   distort:            the inverse along the ray from c: solve r / D(r^2/L^2) = |q_o - c|
//                       for r by safeguarded Newton (to 1e-12 relative, << 1e-9 px).
//
// L is a fixed normalising length, not a parameter, so the YAML rebuilds the model from
// name, params and centre alone: L = 1000 px in the Pixel domain, L = 1 in the Normalized
// domain. Example: a stereographic lens r_d = 2 f tan(theta/2) seen as the pin-hole
// r_u = f tan(theta) is exactly l1 = -L^2 / (4 f^2), l2 = 0.
//
// Valid region: the disc |q_d - c| < r_max, where r_max is the first radius at which
// D <= 0 (the denominator changes sign) or d r_o / d r_d = (D - 2 s D'(s)) / D^2 <= 0 (the
// map stops being one-to-one); r_max is infinite when neither happens. undistort()
// and distort() return std::nullopt outside it.
#pragma once
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/camera/implicit_inverse.h"
#include "core/camera/model.h"

namespace decal {

class DivisionModel : public ImplicitInverseModel {
 public:
  explicit DivisionModel(int terms = 2);

  std::string name() const override { return "division"; }
  std::vector<std::string> param_names() const override;
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<DivisionModel>(*this); }
  std::vector<double> params() const override { return lambda_; }
  void set_params(const std::vector<double>& p) override;  // 1..3 values: sets terms()
  bool accepts_param_count(size_t n) const override { return n >= 1 && n <= 3; }

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override;
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override;

  // undistort with Jacobians of q_o w.r.t. q_d (2x2), the coefficients (2 x terms) and the
  // centre (2x2); distort's follow from them (core/camera/implicit_inverse.h).
  std::optional<cv::Point2d> undistort_with_jacobians(const cv::Point2d& q_d, Eigen::Matrix2d* d_qo_d_qd,
                                                      Matrix2Xd* d_qo_d_params,
                                                      Eigen::Matrix2d* d_qo_d_centre) const override;

  // Newton started from the radius of q_near: two or three iterations instead of a
  // bracketed solve from |q_o - c|. Same result.
  std::optional<cv::Point2d> distort_with_jacobians_near(const cv::Point2d& q_o, const cv::Point2d& q_near,
                                                         Eigen::Matrix2d* d_out_d_in, Matrix2Xd* d_out_d_params,
                                                         Eigen::Matrix2d* d_out_d_centre) const override;

  int terms() const { return static_cast<int>(lambda_.size()); }
  double norm_length() const { return domain() == Domain::Pixel ? 1000.0 : 1.0; }
  // Radius (about c, in the domain's units) of the valid disc; +inf when unbounded.
  double valid_radius() const;

 private:
  double compute_valid_radius(double L) const;
  double D(double s) const {      // 1 + sum l_k s^k
    double d = 1.0, sk = 1.0;
    for (double l : lambda_) { sk *= s; d += l * sk; }
    return d;
  }
  double dD(double s) const {     // dD/ds
    double d = 0.0, sk = 1.0;
    for (size_t k = 0; k < lambda_.size(); ++k) { d += double(k + 1) * lambda_[k] * sk; sk *= s; }
    return d;
  }
  // Root of r / D(r^2/L^2) = ro by Newton from r inside [lo, hi] (bisection when a step
  // leaves the bracket), in place; false when not converged in max_iterations.
  bool newton_radius(double ro, double& r, double lo, double hi, int max_iterations) const;
  std::vector<double> lambda_;
  double rmax_pixel_ = 0.0, rmax_normalized_ = 0.0;  // valid radius for L = 1000 and L = 1
  void update_valid_radius();
};

}  // namespace decal

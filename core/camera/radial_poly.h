// Polynomial radial distortion models about a centre c (Zhang 2000; Ma-Chen-Moore 2003):
//
//   distorted = c + (ideal - c) * f(r),   r = |ideal - c|,   F(r) = r f(r)
//
//   poly-r2     f(r) = 1 + k1 r^2                      (paper 2 "model 2")
//   poly-r2-r4  f(r) = 1 + k1 r^2 + k2 r^4             (paper 2 eq. 3, "model 1", Zhang's)
//   poly-r-r2   f(r) = 1 + k1 r + k2 r^2               (paper 2 eq. 10, "model 3")
//
// Domain: either. Normalized (q = K * distort(x), c usually 0; Zhang's models) or Pixel
// (q = distort(K x), c the distortion centre in pixels; the decoupled method).
//
// Valid domain: the radial map F(r) = r f(r) must be increasing, i.e. r < r_max where r_max
// is the smallest positive root of F'(r) = 1 + sum_i (e_i + 1) k_i r^{e_i} (infinity when
// there is none). distort() refuses ideal points with r >= r_max, undistort() refuses
// distorted points with r_d >= F(r_max): there the inverse is not unique and the lens
// model is not physical. Both return std::nullopt outside.
//
// distort() is exact. undistort():
//   poly-r-r2   analytic, no iteration: the real, non-negative root of the cubic
//               r + k1 r^2 + k2 r^3 = r_d by the closed formula of paper 2 eq. 12-16 (see
//               solve_ma_chen_moore_cubic below).
//   others      safeguarded Newton on F(r) = r_d inside [0, r_max) to 1e-14 relative
//               (far below 1e-9 px / 1e-12 normalized); std::nullopt if it does not converge.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/camera/model.h"

namespace decal {

class RadialPolyModel : public DistortionModel {
 public:
  // `exponents` of r in f(r) (e.g. {2, 4}), one coefficient k_i each. Supported shapes:
  // {e} and {e, 2e} (the valid-domain bound is then a quadratic root).
  RadialPolyModel(std::string name, std::vector<int> exponents);

  std::string name() const override { return name_; }
  std::vector<std::string> param_names() const override;
  std::vector<double> params() const override { return k_; }
  void set_params(const std::vector<double>& p) override;
  const std::vector<int>& exponents() const { return exponents_; }
  // Exponents {2} and {2, 4} about 0 in the Normalized domain are OpenCV's k1, k2.
  std::optional<std::vector<double>> opencv8_equivalent() const override;

  double f(double r) const;                 // 1 + sum k_i r^e_i
  double radial(double r) const { return r * f(r); }  // F(r)
  double radial_derivative(double r) const;           // F'(r)
  // r_max of the header (ideal radius), +infinity when F is increasing everywhere.
  double max_ideal_radius() const { return max_ideal_radius_; }
  // F(r_max): distorted radii at or beyond it have no valid inverse (+infinity if none).
  double max_distorted_radius() const { return max_distorted_radius_; }

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override;
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override;

  // Ideal radius r in [0, r_max) with F(r) = r_d; std::nullopt outside the valid domain.
  virtual std::optional<double> undistort_radius(double r_d) const;
  // The iterative (Newton) solution, available for every model (the reference the
  // analytic poly-r-r2 inverse is tested against).
  std::optional<double> undistort_radius_newton(double r_d) const;

  // Analytic Jacobians of distort() (std::nullopt outside the valid domain).
  //   d/d ideal  = f(r) I + (f'(r)/r) u u^T,   u = ideal - c
  //   d/d k_i    = u r^{e_i}
  //   d/d c      = I - d/d ideal
  std::optional<Eigen::Matrix2d> d_distorted_d_ideal(const cv::Point2d& ideal) const;
  std::optional<Matrix2Xd> d_distorted_d_params(const cv::Point2d& ideal) const;

  std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params,
                                                    Eigen::Matrix2d* d_out_d_centre) const override;

 private:
  void update_limits();  // caches r_max and F(r_max) when the parameters change
  std::string name_;
  std::vector<int> exponents_;
  std::vector<double> k_;
  double max_ideal_radius_ = 0, max_distorted_radius_ = 0;
};

class PolyR2Model : public RadialPolyModel {
 public:
  PolyR2Model() : RadialPolyModel("poly-r2", {2}) {}
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<PolyR2Model>(*this); }
};

class PolyR2R4Model : public RadialPolyModel {
 public:
  PolyR2R4Model() : RadialPolyModel("poly-r2-r4", {2, 4}) {}
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<PolyR2R4Model>(*this); }
};

class PolyRR2Model : public RadialPolyModel {
 public:
  PolyRR2Model() : RadialPolyModel("poly-r-r2", {1, 2}) {}
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<PolyRR2Model>(*this); }
  // Analytic: solve_ma_chen_moore_cubic.
  std::optional<double> undistort_radius(double r_d) const override;
};

// Ma-Chen-Moore analytic undistortion (paper 2 eq. 12-16) along the radius: the root
// r >= 0 of  r + k1 r^2 + k2 r^3 = r_d  with r < r_max. Working in s = r / r_d, i.e.
// y = 1, p = k1 r_d, q = k2 r_d^2 (the paper's x > 0 branch with c folded into the radius;
// its x < 0 branch is the mirror image and gives the same radius):
//   E1 = (36pq + 108yq^2 - 8p^3 + 12 sqrt(3) q sqrt(4q - p^2 + 18pqy + 27y^2q^2 - 4yp^3))^(1/3)
//   E2 = (p^2 - 3q) / (q E1)
//   x1 = E1/(6q) + 2E2/3 - p/(3q),  x2,3 = -E1/(12q) - E2/3 - p/(3q) +- (sqrt(3)/2)(E1/(6q) - 2E2/3) j
// evaluated in complex arithmetic (the cube root by std::cbrt when the radicand is >= 0, in
// polar form otherwise; the square root's sign taken to maximise |E1|, the usual guard
// against cancellation, which only relabels the three roots). Roots with a
// non-zero imaginary part, a negative real part or outside the valid domain are discarded
// and the one closest to r_d is kept.
// For |q| < 1e-5 the formula cancels catastrophically (terms ~ p/q); there the root is the
// quadratic one (q = 0, s0 = 2/(1+sqrt(1+4p))) plus its closed-form second-order correction in q.
std::optional<double> solve_ma_chen_moore_cubic(double r_d, double k1, double k2, double r_max);

}  // namespace decal

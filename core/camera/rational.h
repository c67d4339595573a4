// The rational-function distortion model of Claus & Fitzgibbon ("A rational function lens
// distortion model for general cameras", CVPR 2005), as used by Ricolfe-Viala et al. 2013
// §III-H, eq. 29-35. Registered as "rational". Not OpenCV's "rational" 8-coefficient
// model (that one is "opencv8").
//
// Definition (precisely): with a distortion centre c and a fixed normalising length L
// (L = 1000 px in the Pixel domain, 1 in the Normalized domain),
//   x       = (q_d - c) / L                                      coordinates about c
//   chi(x)  = [x^2, x*y, y^2, x, y, 1]^T                         the lifting, eq. 31
//   n       = A * chi(x),  A = [a11..a16; a21..a26; a31..a36]    3x6, eq. 30
//   q_o     = c + L * (n1 / n3, n2 / n3)                         eq. 32 (dehomogenised)
// params() = the 18 entries of A row-major (a11 a12 ... a36). Identity: a14 = a25 = a36 = 1.
//
// Gauge: (1) A and s*A give the same map: decal's fits normalise a36 = 1 (the centre maps
// to itself up to a16, a26). (2) The centre is a gauge of A: chi(x - c') is a linear
// function of chi(x), so every c gives the same family of maps; c is NOT estimated by the
// fit but fixed by the caller — decal uses the centre found by the projective correction,
// where the map is, by that correction's gauge, the identity to first order.
//
// Direction: undistort (q_d -> q_o) is exact (eq. 32). distort (q_o -> q_d) is solved by a
// radial bracket along the ray from c followed by damped 2-D Newton, to 1e-10 px (or 1e-13 of
// |q_o - c| / L for rays near 90 degrees, whose q_o lie far out); when the target's own ray
// does not reach it inside the valid disc (the map is not radial) Newton starts at the disc's edge.
//
// Valid region: the disc |q_d - c| < valid_radius() on which, on every ray from c, the
// denominator n3 stays positive (its sign at c, a36 > 0), det(dq_o/dq_d) > 0 and the
// radial derivative e^T (dq_o/dq_d) e > 0 — i.e. the map does not fold along any ray.
// It is found by a polar scan (180 rays) when the parameters are set, up to 3 L.
// undistort() and distort() return std::nullopt outside it. A fit whose valid disc does
// not cover the observed points folds inside the image: distortion_fit refuses it.
#pragma once
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/camera/implicit_inverse.h"
#include "core/camera/model.h"

namespace decal {

class RationalModel : public ImplicitInverseModel {
 public:
  using MatrixA = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>;

  RationalModel();  // identity

  std::string name() const override { return "rational"; }
  std::vector<std::string> param_names() const override;
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<RationalModel>(*this); }
  std::vector<double> params() const override;
  void set_params(const std::vector<double>& p) override;
  const MatrixA& A() const { return A_; }
  void set_A(const MatrixA& A);

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override;
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override;

  // undistort with Jacobians: q_o w.r.t. q_d (2x2), the 18 entries of A (2x18, row-major
  // order) and the centre (2x2); distort's follow from them (core/camera/implicit_inverse.h).
  std::optional<cv::Point2d> undistort_with_jacobians(const cv::Point2d& q_d, Eigen::Matrix2d* d_qo_d_qd,
                                                      Matrix2Xd* d_qo_d_params,
                                                      Eigen::Matrix2d* d_qo_d_centre) const override;

  double norm_length() const { return domain() == Domain::Pixel ? 1000.0 : 1.0; }
  double valid_radius() const;

  // The map evaluated without the valid-region test (for the fit's fold check).
  // nullopt only where n3 <= 0.
  std::optional<cv::Point2d> undistort_unchecked(const cv::Point2d& q_d, Eigen::Matrix2d* d_qo_d_qd) const;

 private:
  double compute_valid_radius(double L) const;
  MatrixA A_;
  mutable std::optional<double> rmax_pixel_, rmax_normalized_;
};

}  // namespace decal

// OpenCV's 8-coefficient distortion (OpenCV calls it the "rational model"; mrcal's
// LENSMODEL_OPENCV8), parameters in OpenCV's order k1 k2 p1 p2 k3 k4 k5 k6. Not to be
// confused with decal's `rational` model (Claus-Fitzgibbon lifting).
//
// Normalized domain only, no centre (x = X/Z, y = Y/Z; q = K * distort(x)):
//   r2 = x^2 + y^2,  R = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
//   x_d = x R + 2 p1 x y + p2 (r2 + 2 x^2)
//   y_d = y R + p1 (r2 + 2 y^2) + 2 p2 x y
// (OpenCV's cv::projectPoints formula; the same numbers reproduce it exactly.)
//
// Valid domain: the denominator 1 + k4 r2 + k5 r2^2 + k6 r2^3 must be > 0; with it, distort()
// is exact. undistort() is iterative: Newton on the 2x2 system distort(x) = x_d, started at
// x_d, to |step| <= 1e-12 (normalized), then checked by |distort(x) - x_d| <= 1e-12;
// std::nullopt when it does not converge or the Jacobian is singular (outside the region
// where the map is invertible).
#pragma once
#include "core/camera/model.h"

namespace decal {

class OpenCV8Model : public DistortionModel {
 public:
  OpenCV8Model() : k_(8, 0.0) {}
  std::string name() const override { return "opencv8"; }
  std::vector<std::string> param_names() const override;
  std::unique_ptr<DistortionModel> clone() const override { return std::make_unique<OpenCV8Model>(*this); }
  std::vector<double> params() const override { return k_; }
  void set_params(const std::vector<double>& p) override;
  bool has_centre() const override { return false; }
  std::optional<std::vector<double>> opencv8_equivalent() const override { return k_; }

  std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const override;
  std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const override;

  std::optional<Eigen::Matrix2d> d_distorted_d_ideal(const cv::Point2d& ideal) const;
  std::optional<Matrix2Xd> d_distorted_d_params(const cv::Point2d& ideal) const;  // 2x8
  // d_out_d_centre is zero (no centre).
  std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                    Matrix2Xd* d_out_d_params,
                                                    Eigen::Matrix2d* d_out_d_centre) const override;

 private:
  std::vector<double> k_;  // k1 k2 p1 p2 k3 k4 k5 k6
};

}  // namespace decal

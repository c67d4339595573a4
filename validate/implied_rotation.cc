#include "validate/implied_rotation.h"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal::validate {
namespace {

// 2 (1 - <a,b>) for unit a, b, computed as |a - b|^2: no cancellation for nearby rays
// (1 - <a,b> loses everything below ~1e-16, i.e. angles below ~1e-8 rad).
double squared_chord(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d d = a - b;
  return d.dot(d);
}

double huber(double x, double s) { return x <= s ? x * x : 2.0 * s * x - s * s; }

double cost_of(const cv::Matx33d& R, const std::vector<cv::Vec3d>& v0, const std::vector<cv::Vec3d>& v1,
               double s) {
  double c = 0;
  for (size_t i = 0; i < v0.size(); ++i) c += huber(squared_chord(R * v0[i], v1[i]), s);
  return c;
}

}  // namespace

cv::Matx33d closed_form_rotation(const std::vector<cv::Vec3d>& a, const std::vector<cv::Vec3d>& b) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // sum b_i a_i^T
  for (size_t i = 0; i < a.size(); ++i)
    H += Eigen::Vector3d(b[i][0], b[i][1], b[i][2]) * Eigen::Vector3d(a[i][0], a[i][1], a[i][2]).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R(r, c);
  return out;
}

RotationFit fit_implied_rotation(const std::vector<cv::Vec3d>& v0, const std::vector<cv::Vec3d>& v1,
                                 double s) {
  if (v0.size() != v1.size()) throw NumericalError("implied rotation: vector sets differ in size");
  if (v0.size() < 3) throw NumericalError("implied rotation: the focus region contained too few points (" +
                                          std::to_string(v0.size()) + ")");
  RotationFit fit;
  fit.R10 = closed_form_rotation(v0, v1);
  fit.cost = cost_of(fit.R10, v0, v1, s);
  double lambda = 1e-3;
  for (int it = 0; it < 500 && fit.cost > 0; ++it) {
    fit.iterations = it + 1;
    // Linearise x_i(exp(d) R) ~= x_i - 2 d . (R v0_i x v1_i); Huber as IRLS weights.
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < v0.size(); ++i) {
      const cv::Vec3d a = fit.R10 * v0[i];
      const double x = squared_chord(a, v1[i]);
      const double w = x <= s ? 1.0 : s / x;
      const cv::Vec3d c = a.cross(v1[i]);
      const Eigen::Vector3d J(-2.0 * c[0], -2.0 * c[1], -2.0 * c[2]);
      A += w * J * J.transpose();
      g += w * J * x;
    }
    const double scale = std::max(A.trace() / 3.0, 1e-300);
    bool improved = false;
    while (lambda < 1e12) {
      const Eigen::Vector3d d = -(A + lambda * scale * Eigen::Matrix3d::Identity()).ldlt().solve(g);
      cv::Matx33d dR;
      cv::Rodrigues(cv::Vec3d(d[0], d[1], d[2]), dR);
      const cv::Matx33d R = dR * fit.R10;
      const double c = cost_of(R, v0, v1, s);
      if (c < fit.cost) {
        const double step = d.norm();
        const double gain = (fit.cost - c) / fit.cost;
        fit.R10 = R;
        fit.cost = c;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = step > 1e-15 && gain > 1e-15;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
  }
  return fit;
}

}  // namespace decal::validate

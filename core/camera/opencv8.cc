#include "core/camera/opencv8.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/error.h"

namespace decal {

std::vector<std::string> OpenCV8Model::param_names() const {
  return {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
}

void OpenCV8Model::set_params(const std::vector<double>& p) {
  if (p.size() != 8) throw InputError("opencv8: expected 8 parameters, got " + std::to_string(p.size()));
  for (double v : p)
    if (!std::isfinite(v)) throw InputError("opencv8: parameters must be finite");
  k_ = p;
}

std::optional<cv::Point2d> OpenCV8Model::distort(const cv::Point2d& ideal) const {
  return distort_with_jacobians(ideal, nullptr, nullptr, nullptr);
}

std::optional<cv::Point2d> OpenCV8Model::distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                                Matrix2Xd* d_out_d_params,
                                                                Eigen::Matrix2d* d_out_d_centre) const {
  const double k1 = k_[0], k2 = k_[1], p1 = k_[2], p2 = k_[3], k3 = k_[4], k4 = k_[5], k5 = k_[6], k6 = k_[7];
  const double x = in.x, y = in.y;
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double num = 1 + k1 * r2 + k2 * r4 + k3 * r6;
  const double den = 1 + k4 * r2 + k5 * r4 + k6 * r6;
  if (!(den > 0.0)) return std::nullopt;
  const double R = num / den;
  const cv::Point2d out(x * R + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                        y * R + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (d_out_d_in) {
    // dR/dr2 = (num' den - num den') / den^2
    const double dnum = k1 + 2 * k2 * r2 + 3 * k3 * r4;
    const double dden = k4 + 2 * k5 * r2 + 3 * k6 * r4;
    const double dR = (dnum * den - num * dden) / (den * den);
    const double dRdx = dR * 2 * x, dRdy = dR * 2 * y;
    Eigen::Matrix2d& J = *d_out_d_in;
    J(0, 0) = R + x * dRdx + 2 * p1 * y + p2 * 6 * x;
    J(0, 1) = x * dRdy + 2 * p1 * x + p2 * 2 * y;
    J(1, 0) = y * dRdx + p1 * 2 * x + 2 * p2 * y;
    J(1, 1) = R + y * dRdy + p1 * 6 * y + 2 * p2 * x;
  }
  if (d_out_d_params) {
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 8);
    const double inv = 1.0 / den;
    const double rk[3] = {r2, r4, r6};
    const int num_idx[3] = {0, 1, 4}, den_idx[3] = {5, 6, 7};
    for (int i = 0; i < 3; ++i) {
      J(0, num_idx[i]) = x * rk[i] * inv;
      J(1, num_idx[i]) = y * rk[i] * inv;
      J(0, den_idx[i]) = -x * R * rk[i] * inv;
      J(1, den_idx[i]) = -y * R * rk[i] * inv;
    }
    J(0, 2) = 2 * x * y;
    J(1, 2) = r2 + 2 * y * y;
    J(0, 3) = r2 + 2 * x * x;
    J(1, 3) = 2 * x * y;
  }
  if (d_out_d_centre) d_out_d_centre->setZero();
  return out;
}

std::optional<cv::Point2d> OpenCV8Model::undistort(const cv::Point2d& distorted) const {
  if (!std::isfinite(distorted.x) || !std::isfinite(distorted.y)) return std::nullopt;
  Eigen::Vector2d x(distorted.x, distorted.y);
  const Eigen::Vector2d target(distorted.x, distorted.y);
  const double tol = 1e-12;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d J;
    const auto d = distort_with_jacobians({x[0], x[1]}, &J, nullptr, nullptr);
    if (!d) return std::nullopt;
    const Eigen::Vector2d res = Eigen::Vector2d(d->x, d->y) - target;
    const double det = J.determinant();
    if (!(det > 0.0)) return std::nullopt;  // fold of the map: no unique inverse here
    Eigen::Vector2d step = J.inverse() * res;
    // Damped when a full step would increase the residual (far from the fixed point).
    double scale = 1.0;
    for (int h = 0; h < 30; ++h) {
      const Eigen::Vector2d trial = x - scale * step;
      const auto dt = distort({trial[0], trial[1]});
      if (dt && (Eigen::Vector2d(dt->x, dt->y) - target).norm() <= res.norm()) break;
      scale *= 0.5;
    }
    x -= scale * step;
    if (scale * step.norm() <= tol) {
      const auto check = distort({x[0], x[1]});
      if (check && (Eigen::Vector2d(check->x, check->y) - target).norm() <= tol) return cv::Point2d(x[0], x[1]);
    }
  }
  return std::nullopt;
}

std::optional<Eigen::Matrix2d> OpenCV8Model::d_distorted_d_ideal(const cv::Point2d& ideal) const {
  Eigen::Matrix2d J;
  if (!distort_with_jacobians(ideal, &J, nullptr, nullptr)) return std::nullopt;
  return J;
}

std::optional<Matrix2Xd> OpenCV8Model::d_distorted_d_params(const cv::Point2d& ideal) const {
  Matrix2Xd J;
  if (!distort_with_jacobians(ideal, nullptr, &J, nullptr)) return std::nullopt;
  return J;
}

}  // namespace decal

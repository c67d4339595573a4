#include "core/camera/double_sphere.h"

#include <cmath>

#include "core/error.h"

namespace decal {

void DoubleSphereModel::set_params(const std::vector<double>& p) {
  require_finite_params(p, 2);
  xi_ = p[0];
  alpha_ = p[1];
}

bool DoubleSphereModel::params_in_range() const {
  return xi_ >= -1 && xi_ <= 1 && alpha_ >= 0 && alpha_ <= 1 && domain() == Domain::Normalized;
}

double DoubleSphereModel::w2() const {
  const double w1 = alpha_ <= 0.5 ? alpha_ / (1 - alpha_) : (1 - alpha_) / alpha_;
  return (w1 + xi_) / std::sqrt(2 * w1 * xi_ + xi_ * xi_ + 1);
}

std::optional<cv::Point2d> DoubleSphereModel::project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                         Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                         Matrix2Xd* d_out_d_params) const {
  if (!X.allFinite() || !params_in_range()) return std::nullopt;
  const double x = X[0], y = X[1], z = X[2];
  const double r2 = x * x + y * y, d1 = std::sqrt(r2 + z * z);
  if (!(d1 > 0) || !(z > -w2() * d1)) return std::nullopt;
  const double k = xi_ * d1 + z, d2 = std::sqrt(r2 + k * k);
  const double eta = alpha_ * d2 + (1 - alpha_) * k;  // m = (x, y) / eta
  if (!(eta > 0)) return std::nullopt;
  const double ie = 1 / eta, ie2 = ie * ie;
  if (d_out_d_X) {
    // grad eta = alpha grad d2 + (1 - alpha) grad k, grad k = xi X / d1 + e_z,
    // grad d2 = ((x, y, 0) + k grad k) / d2;  dm/dX = [I 0] / eta - (x, y)^T grad eta / eta^2
    const Eigen::Vector3d dk = xi_ * X / d1 + Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d dd2 = (Eigen::Vector3d(x, y, 0) + k * dk) / d2;
    const Eigen::RowVector3d de = (alpha_ * dd2 + (1 - alpha_) * dk).transpose();
    Eigen::Matrix<double, 2, 3>& J = *d_out_d_X;
    J << ie, 0, 0, 0, ie, 0;
    J.row(0) -= x * ie2 * de;
    J.row(1) -= y * ie2 * de;
  }
  if (d_out_d_params) {
    // deta/dxi = d1 (alpha k / d2 + 1 - alpha), deta/dalpha = d2 - k
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 2);
    const double de_dxi = d1 * (alpha_ * k / d2 + 1 - alpha_), de_dalpha = d2 - k;
    J << -x * ie2 * de_dxi, -x * ie2 * de_dalpha, -y * ie2 * de_dxi, -y * ie2 * de_dalpha;
  }
  return cv::Point2d(x * ie, y * ie);
}

std::optional<cv::Vec3d> DoubleSphereModel::unproject_ray(const cv::Point2d& m) const {
  if (!std::isfinite(m.x) || !std::isfinite(m.y) || !params_in_range()) return std::nullopt;
  const double r2 = m.x * m.x + m.y * m.y;
  const double a = alpha_, s = 1 - (2 * a - 1) * r2;
  if (!(s > 0)) return std::nullopt;  // alpha > 0.5: r^2 >= 1 / (2 alpha - 1)
  const double mz = (1 - a * a * r2) / (a * std::sqrt(s) + 1 - a);
  const double disc = mz * mz + (1 - xi_ * xi_) * r2;
  if (!(disc >= 0)) return std::nullopt;
  const double k = (mz * xi_ + std::sqrt(disc)) / (mz * mz + r2);
  const cv::Vec3d X(k * m.x, k * m.y, k * mz - xi_);
  const double n = cv::norm(X);
  // the projection's own bound, so that every ray given back projects
  if (!(n > 0) || !(X[2] > -w2() * n)) return std::nullopt;
  return X / n;
}

}  // namespace decal

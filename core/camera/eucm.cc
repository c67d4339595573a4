#include "core/camera/eucm.h"

#include <cmath>

#include "core/error.h"

namespace decal {

void EucmModel::set_params(const std::vector<double>& p) {
  require_finite_params(p, 2);
  alpha_ = p[0];
  beta_ = p[1];
}

bool EucmModel::params_in_range() const {
  return alpha_ >= 0 && alpha_ <= 1 && beta_ > 0 && domain() == Domain::Normalized;
}

std::optional<cv::Point2d> EucmModel::project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                 Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                 Matrix2Xd* d_out_d_params) const {
  if (!X.allFinite() || !params_in_range()) return std::nullopt;
  const double x = X[0], y = X[1], z = X[2];
  const double r2 = x * x + y * y, d = std::sqrt(beta_ * r2 + z * z);
  if (!(d > 0) || !(z > -w() * d)) return std::nullopt;
  const double eta = alpha_ * d + (1 - alpha_) * z;  // m = (x, y) / eta
  if (!(eta > 0)) return std::nullopt;
  const double ie = 1 / eta, ie2 = ie * ie;
  if (d_out_d_X) {
    // grad eta = alpha (beta x, beta y, z) / d + (1 - alpha) e_z;  dm/dX = [I 0] / eta - (x, y)^T grad eta / eta^2
    const Eigen::RowVector3d de(alpha_ * beta_ * x / d, alpha_ * beta_ * y / d, alpha_ * z / d + 1 - alpha_);
    Eigen::Matrix<double, 2, 3>& J = *d_out_d_X;
    J << ie, 0, 0, 0, ie, 0;
    J.row(0) -= x * ie2 * de;
    J.row(1) -= y * ie2 * de;
  }
  if (d_out_d_params) {
    // deta/dalpha = d - z, deta/dbeta = alpha r^2 / (2 d)
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 2);
    const double de_da = d - z, de_db = alpha_ * r2 / (2 * d);
    J << -x * ie2 * de_da, -x * ie2 * de_db, -y * ie2 * de_da, -y * ie2 * de_db;
  }
  return cv::Point2d(x * ie, y * ie);
}

std::optional<cv::Vec3d> EucmModel::unproject_ray(const cv::Point2d& m) const {
  if (!std::isfinite(m.x) || !std::isfinite(m.y) || !params_in_range()) return std::nullopt;
  // X = (m, mz) with alpha |(sqrt(beta) m, mz)| + (1 - alpha) mz = 1: the root of
  // (2 alpha - 1) mz^2 + 2 (1 - alpha) mz - (1 - alpha^2 beta r^2) = 0 on the lens's side
  const double r2 = m.x * m.x + m.y * m.y, a = alpha_;
  const double s = 1 - (2 * a - 1) * beta_ * r2;
  if (!(s > 0)) return std::nullopt;  // alpha > 0.5: r^2 >= 1 / ((2 alpha - 1) beta)
  const double mz = (1 - a * a * beta_ * r2) / (a * std::sqrt(s) + 1 - a);
  const cv::Vec3d X(m.x, m.y, mz);
  const double n = cv::norm(X);
  // the projection's own bound, so that every ray given back projects
  if (!(X[2] > -w() * std::sqrt(beta_ * r2 + mz * mz))) return std::nullopt;
  return X / n;
}

}  // namespace decal

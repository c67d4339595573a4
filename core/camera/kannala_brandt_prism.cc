#include "core/camera/kannala_brandt_prism.h"

#include <cmath>

#include <Eigen/LU>  // the 2x2 inverse

namespace decal {

namespace {
// Below this the non-radial step is no longer close to the identity (see the header's domain).
constexpr double kMinStepDeterminant = 0.25;
}  // namespace

std::vector<double> KannalaBrandtPrismModel::params() const {
  std::vector<double> p = kb_.params();
  p.insert(p.end(), ps_.begin(), ps_.end());
  return p;
}

void KannalaBrandtPrismModel::set_params(const std::vector<double>& p) {
  require_finite_params(p, 10);
  kb_.set_params(std::vector<double>(p.begin(), p.begin() + 4));
  ps_.assign(p.begin() + 4, p.end());
}

std::optional<std::vector<double>> KannalaBrandtPrismModel::fisheye_equivalent() const {
  for (double v : ps_)
    if (v != 0) return std::nullopt;
  return kb_.params();
}

cv::Point2d KannalaBrandtPrismModel::step(const cv::Point2d& ab, Eigen::Matrix2d* d_m_d_ab,
                                          Eigen::Matrix<double, 2, 6>* d_m_d_ps) const {
  const double a = ab.x, b = ab.y, r2 = a * a + b * b, r4 = r2 * r2;
  const double p1 = ps_[0], p2 = ps_[1], s1 = ps_[2], s2 = ps_[3], s3 = ps_[4], s4 = ps_[5];
  if (d_m_d_ab) {
    // d(rho^2)/da = 2a, d(rho^4)/da = 4 rho^2 a (the same in b)
    const double gx = 2 * s1 + 4 * s2 * r2, gy = 2 * s3 + 4 * s4 * r2;
    Eigen::Matrix2d& J = *d_m_d_ab;
    J(0, 0) = 1 + 2 * p1 * b + 6 * p2 * a + gx * a;
    J(0, 1) = 2 * p1 * a + 2 * p2 * b + gx * b;
    J(1, 0) = 2 * p1 * a + 2 * p2 * b + gy * a;
    J(1, 1) = 1 + 6 * p1 * b + 2 * p2 * a + gy * b;
  }
  if (d_m_d_ps) *d_m_d_ps << 2 * a * b, r2 + 2 * a * a, r2, r4, 0, 0, r2 + 2 * b * b, 2 * a * b, 0, 0, r2, r4;
  return {a + 2 * p1 * a * b + p2 * (r2 + 2 * a * a) + s1 * r2 + s2 * r4,
          b + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b + s3 * r2 + s4 * r4};
}

std::optional<cv::Point2d> KannalaBrandtPrismModel::project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                               Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                               Matrix2Xd* d_out_d_params) const {
  if (domain() != Domain::Normalized) return std::nullopt;
  Eigen::Matrix<double, 2, 3> J_ab_X;
  Matrix2Xd J_ab_k;
  const auto ab = kb_.project_ray_with_jacobians(X, d_out_d_X ? &J_ab_X : nullptr, d_out_d_params ? &J_ab_k : nullptr);
  if (!ab) return std::nullopt;
  Eigen::Matrix2d J_m_ab;
  Eigen::Matrix<double, 2, 6> J_m_ps;
  const cv::Point2d m = step(*ab, &J_m_ab, d_out_d_params ? &J_m_ps : nullptr);
  if (!(J_m_ab.determinant() > kMinStepDeterminant)) return std::nullopt;
  if (d_out_d_X) *d_out_d_X = J_m_ab * J_ab_X;
  if (d_out_d_params) {
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 10);
    J.leftCols<4>() = J_m_ab * J_ab_k;
    J.rightCols<6>() = J_m_ps;
  }
  return m;
}

std::optional<cv::Vec3d> KannalaBrandtPrismModel::unproject_ray(const cv::Point2d& m) const {
  if (!std::isfinite(m.x) || !std::isfinite(m.y) || domain() != Domain::Normalized) return std::nullopt;
  // Newton on step(ab) = m from ab = m: the step is near the identity inside the domain.
  cv::Point2d ab = m;
  const double tol = 1e-15 * (1 + std::hypot(m.x, m.y));
  bool converged = false;
  for (int it = 0; it < 60 && !converged; ++it) {
    Eigen::Matrix2d J;
    const cv::Point2d e = step(ab, &J, nullptr) - m;
    if (std::hypot(e.x, e.y) <= tol) {
      converged = true;
      break;
    }
    const double det = J.determinant();
    if (!(det > kMinStepDeterminant)) return std::nullopt;
    const Eigen::Vector2d d = J.inverse() * Eigen::Vector2d(e.x, e.y);
    ab -= cv::Point2d(d[0], d[1]);
  }
  if (!converged) {
    const cv::Point2d e = step(ab, nullptr, nullptr) - m;
    if (!(std::hypot(e.x, e.y) <= 1e3 * tol)) return std::nullopt;
  }
  Eigen::Matrix2d J;
  step(ab, &J, nullptr);
  if (!(J.determinant() > kMinStepDeterminant)) return std::nullopt;
  return kb_.unproject_ray(ab);
}

}  // namespace decal

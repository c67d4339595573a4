#include "core/camera/kannala_brandt.h"

#include <cmath>

#include "core/error.h"

namespace decal {

namespace {
// Below this radius OpenCV takes x_d = x (theta_d / r = 1); so does decal, to match it.
constexpr double kTinyRadius = 1e-8;
// |theta_d(theta) - rho| / rho accepted where Newton's step stalls at the rounding level
// (next to the fold): a few units of double rounding, 1e-11 px at a focal length of 1000 px.
constexpr double kFoldResidual = 1e-14;
}  // namespace

double KannalaBrandtModel::theta_d(double t) const {
  const double t2 = t * t;
  return t * (1 + t2 * (k_[0] + t2 * (k_[1] + t2 * (k_[2] + t2 * k_[3]))));
}

double KannalaBrandtModel::d_theta_d(double t) const {
  const double t2 = t * t;
  return 1 + t2 * (3 * k_[0] + t2 * (5 * k_[1] + t2 * (7 * k_[2] + t2 * 9 * k_[3])));
}

void KannalaBrandtModel::set_params(const std::vector<double>& p) {
  require_finite_params(p, 4);
  k_ = p;
  // First zero of dtheta_d/dtheta in (0, pi): a scan fine enough for a degree-8 polynomial,
  // then bisection.
  theta_max_ = M_PI;
  const int steps = 4000;
  double lo = 0;
  for (int i = 1; i <= steps; ++i) {
    const double t = M_PI * i / steps;
    if (!(d_theta_d(t) > 0)) {
      double hi = t;
      for (int b = 0; b < 100 && hi - lo > 1e-16; ++b) {
        const double mid = 0.5 * (lo + hi);
        (d_theta_d(mid) > 0 ? lo : hi) = mid;
      }
      theta_max_ = lo;
      break;
    }
    lo = t;
  }
}

std::optional<cv::Point2d> KannalaBrandtModel::distort(const cv::Point2d& ideal) const {
  return distort_with_jacobians(ideal, nullptr, nullptr, nullptr);
}

std::optional<cv::Point2d> KannalaBrandtModel::distort_with_jacobians(const cv::Point2d& in,
                                                                      Eigen::Matrix2d* d_out_d_in,
                                                                      Matrix2Xd* d_out_d_params,
                                                                      Eigen::Matrix2d* d_out_d_centre) const {
  const double x = in.x, y = in.y;
  if (!std::isfinite(x) || !std::isfinite(y) || domain() != Domain::Normalized) return std::nullopt;
  const double r = std::sqrt(x * x + y * y);
  const double t = std::atan(r);
  if (!(t < theta_max_)) return std::nullopt;
  const bool tiny = r <= kTinyRadius;
  const double td = theta_d(t);
  const double s = tiny ? 1.0 : td / r;       // x_d = s x
  const double t_over_r = tiny ? 1.0 : t / r;
  if (d_out_d_in) {
    // dx_d/dx = s I + (ds/dr / r) x x^T,  ds/dr = (theta_d' / (1 + r^2) - s) / r
    const double g = tiny ? 2 * (k_[0] - 1.0 / 3.0) : (d_theta_d(t) / (1 + r * r) - s) / (r * r);
    Eigen::Matrix2d& J = *d_out_d_in;
    J(0, 0) = s + g * x * x;
    J(0, 1) = J(1, 0) = g * x * y;
    J(1, 1) = s + g * y * y;
  }
  if (d_out_d_params) {
    // dx_d/dk_i = x theta^(2i+1) / r
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 4);
    const double t2 = t * t;
    double f = t_over_r;
    for (int i = 0; i < 4; ++i) {
      f *= t2;
      J(0, i) = x * f;
      J(1, i) = y * f;
    }
  }
  if (d_out_d_centre) d_out_d_centre->setZero();
  return cv::Point2d(x * s, y * s);
}

std::optional<double> KannalaBrandtModel::theta_of(double rho) const {
  // theta_d increases on [0, theta_max): a unique root when rho is below its value there.
  if (!(rho > 0 && rho < theta_d(theta_max_))) return std::nullopt;
  double lo = 0, hi = theta_max_;
  double t = std::min(rho, 0.5 * (lo + hi));
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  bool converged = false;
  // Near the fold dtheta_d/dtheta -> 0 and a step cannot get below the rounding of theta_d
  // divided by it: there the best iterate is taken when theta_d meets rho to rounding.
  double best_t = t, best_f = HUGE_VAL;
  for (int it = 0; it < 200 && !converged; ++it) {
    const double f = theta_d(t) - rho;
    if (f == 0) break;
    if (std::abs(f) < best_f) best_f = std::abs(f), best_t = t;
    (f > 0 ? hi : lo) = t;
    double next = t - f / d_theta_d(t);
    if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);  // bisection when Newton leaves the bracket
    converged = std::abs(next - t) <= 1e-14 * std::max(1.0, t) || hi - lo <= 1e-15;
    t = next;
  }
  if (!converged && !(theta_d(t) == rho)) {
    if (!(best_f <= kFoldResidual * rho)) return std::nullopt;
    return best_t;
  }
  return t;
}

std::optional<cv::Point2d> KannalaBrandtModel::undistort(const cv::Point2d& distorted) const {
  const double xd = distorted.x, yd = distorted.y;
  if (!std::isfinite(xd) || !std::isfinite(yd) || domain() != Domain::Normalized) return std::nullopt;
  const double rho = std::sqrt(xd * xd + yd * yd);
  if (rho <= kTinyRadius) return distorted;  // distort() is the identity there
  const auto t = theta_of(rho);
  if (!t || !(*t < M_PI / 2)) return std::nullopt;
  const double r = std::tan(*t);
  if (!std::isfinite(r)) return std::nullopt;
  return cv::Point2d(xd * r / rho, yd * r / rho);
}

std::optional<cv::Vec3d> KannalaBrandtModel::unproject_ray(const cv::Point2d& m) const {
  if (!std::isfinite(m.x) || !std::isfinite(m.y) || domain() != Domain::Normalized) return std::nullopt;
  const double rho = std::sqrt(m.x * m.x + m.y * m.y);
  if (rho <= kTinyRadius) return cv::normalize(cv::Vec3d(m.x, m.y, 1.0));
  const auto t = theta_of(rho);
  if (!t) return std::nullopt;
  const double s = std::sin(*t) / rho;
  return cv::Vec3d(m.x * s, m.y * s, std::cos(*t));
}

std::optional<cv::Point2d> KannalaBrandtModel::project_ray(const cv::Vec3d& X) const {
  return project_ray_with_jacobians(Eigen::Vector3d(X[0], X[1], X[2]), nullptr, nullptr);
}

std::optional<cv::Point2d> KannalaBrandtModel::project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                          Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                          Matrix2Xd* d_out_d_params) const {
  if (!X.allFinite() || domain() != Domain::Normalized) return std::nullopt;
  const double x = X[0], y = X[1], z = X[2];
  const double r2 = x * x + y * y, r = std::sqrt(r2), rho2 = r2 + z * z;
  // Near the axis in front, X/Z is well conditioned and OpenCV's small-radius rule applies.
  if (z > 0 && r <= kTinyRadius * z) return DistortionModel::project_ray_with_jacobians(X, d_out_d_X, d_out_d_params);
  if (!(r > 0)) return std::nullopt;  // on the axis behind the camera
  const double t = std::atan2(r, z);
  if (!(t < theta_max_)) return std::nullopt;
  const double td = theta_d(t), s = td / r;  // m = s (x, y)
  if (d_out_d_X) {
    // ds/dX = (theta_d' dtheta/dX r - theta_d dr/dX) / r^2, dtheta/dX = (z x / r, z y / r, -r) / rho^2
    const double dtd = d_theta_d(t);
    const Eigen::Vector3d dt_dX(z * x / (r * rho2), z * y / (r * rho2), -r / rho2);
    const Eigen::Vector3d dr_dX(x / r, y / r, 0);
    const Eigen::RowVector3d ds_dX = ((dtd * r) * dt_dX - td * dr_dX).transpose() / r2;
    Eigen::Matrix<double, 2, 3>& J = *d_out_d_X;
    J << s, 0, 0, 0, s, 0;
    J.row(0) += x * ds_dX;
    J.row(1) += y * ds_dX;
  }
  if (d_out_d_params) {
    Matrix2Xd& J = *d_out_d_params;
    J.resize(2, 4);
    const double t2 = t * t;
    double f = t / r;
    for (int i = 0; i < 4; ++i) {
      f *= t2;
      J(0, i) = x * f;
      J(1, i) = y * f;
    }
  }
  return cv::Point2d(x * s, y * s);
}

}  // namespace decal

#include "core/camera/division.h"

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "core/error.h"

namespace decal {

DivisionModel::DivisionModel(int terms) : lambda_(terms, 0.0) {
  if (terms < 1 || terms > 3) throw InputError("division model takes 1 to 3 coefficients");
  domain_ = Domain::Pixel;
  update_valid_radius();
}

std::vector<std::string> DivisionModel::param_names() const {
  std::vector<std::string> n;
  for (int k = 1; k <= terms(); ++k) n.push_back("lambda" + std::to_string(k));
  return n;
}

void DivisionModel::set_params(const std::vector<double>& p) {
  if (!accepts_param_count(p.size())) throw InputError("division model takes 1 to 3 coefficients");
  lambda_ = p;
  update_valid_radius();
}

void DivisionModel::update_valid_radius() {
  rmax_pixel_ = compute_valid_radius(1000.0);
  rmax_normalized_ = compute_valid_radius(1.0);
}

double DivisionModel::valid_radius() const {
  return domain() == Domain::Pixel ? rmax_pixel_ : rmax_normalized_;
}

double DivisionModel::compute_valid_radius(double L) const {
  // Scan s = (r/L)^2 outward for the first failure of D > 0 or D - 2 s D' > 0, then bisect.
  auto ok = [&](double s) { return D(s) > 0.0 && D(s) - 2.0 * s * dD(s) > 0.0; };
  const double s_far = 1e4;  // r = 100 L: far beyond any image
  double prev = 0.0;
  for (double s = 1e-3; s <= s_far; s *= 1.05) {
    if (!ok(s)) {
      double lo = prev, hi = s;
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (ok(mid) ? lo : hi) = mid;
      }
      return L * std::sqrt(lo);
    }
    prev = s;
  }
  return std::numeric_limits<double>::infinity();
}

std::optional<cv::Point2d> DivisionModel::undistort_with_jacobians(const cv::Point2d& q_d,
                                                                   Eigen::Matrix2d* d_qo_d_qd,
                                                                   Matrix2Xd* d_qo_d_params,
                                                                   Eigen::Matrix2d* d_qo_d_centre) const {
  const double L = norm_length();
  const Eigen::Vector2d d(q_d.x - centre_.x, q_d.y - centre_.y);
  const double s = d.squaredNorm() / (L * L);
  const double Ds = D(s);
  // the radial map must be positive and monotone on the whole segment [0, r]
  if (!(d.norm() < valid_radius())) return std::nullopt;
  const Eigen::Vector2d o = d / Ds;
  if (d_qo_d_qd || d_qo_d_centre) {
    // d(d/D)/dd = I/D - d * D'(s) * (2 d^T / L^2) / D^2
    const Eigen::Matrix2d J = Eigen::Matrix2d::Identity() / Ds - (2.0 * dD(s) / (L * L * Ds * Ds)) * d * d.transpose();
    if (d_qo_d_qd) *d_qo_d_qd = J;
    if (d_qo_d_centre) *d_qo_d_centre = Eigen::Matrix2d::Identity() - J;
  }
  if (d_qo_d_params) {
    d_qo_d_params->resize(2, terms());
    double sk = 1.0;
    for (int k = 0; k < terms(); ++k) {
      sk *= s;
      d_qo_d_params->col(k) = -o * (sk / Ds);
    }
  }
  return cv::Point2d(centre_.x + o.x(), centre_.y + o.y());
}

std::optional<cv::Point2d> DivisionModel::undistort(const cv::Point2d& q_d) const {
  return undistort_with_jacobians(q_d, nullptr, nullptr, nullptr);
}

bool DivisionModel::newton_radius(double ro, double& r, double lo, double hi, int max_iterations) const {
  const double L2 = norm_length() * norm_length();
  for (int it = 0; it < max_iterations; ++it) {
    const double s = r * r / L2;
    const double Ds = D(s);
    const double gv = r / Ds - ro;
    if (std::abs(gv) <= 4e-16 * std::max(1.0, ro)) return true;  // g at rounding level: r is exact
    if (gv > 0) hi = r; else lo = r;
    const double dg = (Ds - 2.0 * s * dD(s)) / (Ds * Ds);
    double rn = r - gv / dg;
    if (!(rn > lo && rn < hi)) rn = 0.5 * (lo + hi);
    // Quadratic convergence: after a step of relative size 1e-7 the new iterate is within
    // ~1e-14 relative (<< 1e-9 px). A small step alone is no proof: next to a pole of 1/D
    // (huge g) Newton creeps at first.
    const bool converged = std::abs(rn - r) <= 1e-7 * std::max(1.0, r) && std::abs(gv) <= 1e-6 * std::max(1.0, ro);
    r = rn;
    if (converged) return true;
  }
  return false;
}

std::optional<cv::Point2d> DivisionModel::distort(const cv::Point2d& q_o) const {
  const double L = norm_length();
  const double ro = std::hypot(q_o.x - centre_.x, q_o.y - centre_.y);
  if (!std::isfinite(ro)) return std::nullopt;
  if (ro == 0.0) return centre_;
  const double rmax = valid_radius();
  // g(r) = r / D(r^2/L^2) - ro is increasing on [0, rmax); bracket then Newton + bisection.
  auto g = [&](double r) { return r / D(r * r / (L * L)) - ro; };
  double lo = 0.0, hi;
  if (std::isfinite(rmax)) {
    hi = rmax * (1.0 - 1e-12);
    if (g(hi) < 0.0) return std::nullopt;  // beyond the image of the valid disc
  } else {
    hi = std::max(ro, L);
    int n = 0;
    while (g(hi) < 0.0) {
      hi *= 2.0;
      if (++n > 60) return std::nullopt;
    }
  }
  double r = std::min(std::max(ro, lo), hi);
  newton_radius(ro, r, lo, hi, 200);
  const double k = r / ro;
  return cv::Point2d(centre_.x + k * (q_o.x - centre_.x), centre_.y + k * (q_o.y - centre_.y));
}

std::optional<cv::Point2d> DivisionModel::distort_with_jacobians_near(const cv::Point2d& q_o, const cv::Point2d& q_near,
                                                                      Eigen::Matrix2d* d_out_d_in,
                                                                      Matrix2Xd* d_out_d_params,
                                                                      Eigen::Matrix2d* d_out_d_centre) const {
  // (sqrt rather than hypot: the inputs are pixels, far from overflow; hypot was 5 % of a calibration)
  const double ro = std::sqrt((q_o.x - centre_.x) * (q_o.x - centre_.x) + (q_o.y - centre_.y) * (q_o.y - centre_.y));
  const double r0 =
      std::sqrt((q_near.x - centre_.x) * (q_near.x - centre_.x) + (q_near.y - centre_.y) * (q_near.y - centre_.y));
  const double rmax = valid_radius();
  // Newton from |q_near - c| without bracketing: when it stays inside (0, rmax) and
  // converges it found the root (g is increasing there); otherwise the bracketed solve.
  double r = r0;
  if (!(ro > 0.0 && std::isfinite(ro) && r0 > 0.0 && r0 < rmax &&
        newton_radius(ro, r, 0.0, std::isfinite(rmax) ? rmax : std::numeric_limits<double>::max(), 8)))
    return distort_with_jacobians(q_o, d_out_d_in, d_out_d_params, d_out_d_centre);
  const double k = r / ro;
  return with_distort_jacobians({centre_.x + k * (q_o.x - centre_.x), centre_.y + k * (q_o.y - centre_.y)},
                                d_out_d_in, d_out_d_params, d_out_d_centre);
}

}  // namespace decal

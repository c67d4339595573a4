#include "core/camera/radial_poly.h"

#include <cmath>
#include <complex>
#include <limits>

#include "core/error.h"

namespace decal {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest positive root s of a s^2 + b s + 1 = 0 (+inf if none). Stable form of the
// quadratic formula: the roots are Q/a and 1/Q with Q = -(b + sign(b) sqrt(D))/2.
double smallest_positive_root(double a, double b) {
  if (a == 0.0) return b < 0.0 ? -1.0 / b : kInf;
  const double D = b * b - 4.0 * a;
  if (D < 0.0) return kInf;
  const double Q = -0.5 * (b + std::copysign(std::sqrt(D), b));
  double best = kInf;
  for (double s : {Q / a, Q != 0.0 ? 1.0 / Q : kInf})
    if (s > 0.0 && s < best) best = s;
  return best;
}
}  // namespace

RadialPolyModel::RadialPolyModel(std::string name, std::vector<int> exponents)
    : name_(std::move(name)), exponents_(std::move(exponents)), k_(exponents_.size(), 0.0) {
  update_limits();
}

std::optional<std::vector<double>> RadialPolyModel::opencv8_equivalent() const {
  if (domain() != Domain::Normalized || centre() != cv::Point2d(0, 0)) return std::nullopt;
  if (exponents_ != std::vector<int>{2} && exponents_ != std::vector<int>{2, 4}) return std::nullopt;
  std::vector<double> c(8, 0.0);
  for (size_t i = 0; i < k_.size(); ++i) c[i] = k_[i];
  return c;
}

std::vector<std::string> RadialPolyModel::param_names() const {
  std::vector<std::string> n;
  for (size_t i = 0; i < k_.size(); ++i) n.push_back("k" + std::to_string(i + 1));
  return n;
}

void RadialPolyModel::set_params(const std::vector<double>& p) {
  if (p.size() != k_.size())
    throw InputError(name_ + ": expected " + std::to_string(k_.size()) + " parameters, got " +
                     std::to_string(p.size()));
  for (double v : p)
    if (!std::isfinite(v)) throw InputError(name_ + ": parameters must be finite");
  k_ = p;
  update_limits();
}

namespace {
double ipow(double r, int e) {
  double v = 1.0;
  for (int i = 0; i < e; ++i) v *= r;
  return v;
}
}  // namespace

double RadialPolyModel::f(double r) const {
  double v = 1.0;
  for (size_t i = 0; i < k_.size(); ++i) v += k_[i] * ipow(r, exponents_[i]);
  return v;
}

double RadialPolyModel::radial_derivative(double r) const {
  double v = 1.0;
  for (size_t i = 0; i < k_.size(); ++i) v += (exponents_[i] + 1) * k_[i] * ipow(r, exponents_[i]);
  return v;
}

void RadialPolyModel::update_limits() {
  // F'(r) = 1 + b s + a s^2 with s = r^e: (e+1) k1 and (2e+1) k2.
  const int e = exponents_[0];
  const double b = (e + 1) * k_[0];
  const double a = k_.size() > 1 ? (exponents_[1] + 1) * k_[1] : 0.0;
  const double s = smallest_positive_root(a, b);
  max_ideal_radius_ = std::isinf(s) ? kInf : std::pow(s, 1.0 / e);
  max_distorted_radius_ = std::isinf(max_ideal_radius_) ? kInf : radial(max_ideal_radius_);
}

std::optional<cv::Point2d> RadialPolyModel::distort(const cv::Point2d& ideal) const {
  const cv::Point2d u = ideal - centre_;
  const double r = std::sqrt(u.x * u.x + u.y * u.y);
  if (!(r < max_ideal_radius())) return std::nullopt;
  return centre_ + u * f(r);
}

std::optional<cv::Point2d> RadialPolyModel::undistort(const cv::Point2d& distorted) const {
  const cv::Point2d ud = distorted - centre_;
  const double rd = std::sqrt(ud.x * ud.x + ud.y * ud.y);
  if (!std::isfinite(rd)) return std::nullopt;
  if (rd == 0.0) return centre_;
  const auto r = undistort_radius(rd);
  if (!r) return std::nullopt;
  return centre_ + ud * (*r / rd);
}

std::optional<double> RadialPolyModel::undistort_radius(double r_d) const {
  return undistort_radius_newton(r_d);
}

std::optional<double> RadialPolyModel::undistort_radius_newton(double r_d) const {
  if (!(r_d >= 0.0) || !std::isfinite(r_d)) return std::nullopt;
  if (r_d == 0.0) return 0.0;
  if (!(r_d < max_distorted_radius())) return std::nullopt;
  // F is increasing on [0, r_max): bracket the root, Newton with bisection fallback.
  double lo = 0.0, hi = max_ideal_radius();
  if (std::isinf(hi)) {
    hi = r_d;
    for (int i = 0; i < 200 && radial(hi) < r_d; ++i) hi *= 2.0;
    if (radial(hi) < r_d) return std::nullopt;
  }
  double r = r_d < hi ? r_d : 0.5 * (lo + hi);  // f ~ 1: the distorted radius is a good start
  const double tol = 1e-14 * std::max(1.0, r_d);
  for (int it = 0; it < 100; ++it) {
    const double g = radial(r) - r_d;
    if (g == 0.0) return r;
    if (g > 0.0) hi = r; else lo = r;
    const double dg = radial_derivative(r);
    double next = r - g / dg;
    if (!(dg > 0.0) || !(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - r);
    r = next;
    if (step <= tol || hi - lo <= tol) return r;
  }
  return std::nullopt;
}

std::optional<Eigen::Matrix2d> RadialPolyModel::d_distorted_d_ideal(const cv::Point2d& ideal) const {
  Eigen::Matrix2d J;
  if (!distort_with_jacobians(ideal, &J, nullptr, nullptr)) return std::nullopt;
  return J;
}

std::optional<Matrix2Xd> RadialPolyModel::d_distorted_d_params(const cv::Point2d& ideal) const {
  Matrix2Xd J;
  if (!distort_with_jacobians(ideal, nullptr, &J, nullptr)) return std::nullopt;
  return J;
}

std::optional<cv::Point2d> RadialPolyModel::distort_with_jacobians(const cv::Point2d& in,
                                                                   Eigen::Matrix2d* d_out_d_in,
                                                                   Matrix2Xd* d_out_d_params,
                                                                   Eigen::Matrix2d* d_out_d_centre) const {
  const cv::Point2d u = in - centre_;
  const double r = std::sqrt(u.x * u.x + u.y * u.y);
  if (!(r < max_ideal_radius())) return std::nullopt;
  const double fr = f(r);
  if (d_out_d_in || d_out_d_centre) {
    Eigen::Matrix2d J = fr * Eigen::Matrix2d::Identity();
    if (r > 0.0) {
      // f'(r)/r = sum k_i e_i r^(e_i - 2); the u u^T factor keeps it bounded as r -> 0.
      double fp_over_r = 0.0;
      for (size_t i = 0; i < k_.size(); ++i)
        fp_over_r += exponents_[i] == 1 ? k_[i] / r : k_[i] * exponents_[i] * ipow(r, exponents_[i] - 2);
      const Eigen::Vector2d uv(u.x, u.y);
      J += fp_over_r * uv * uv.transpose();
    }
    if (d_out_d_in) *d_out_d_in = J;
    if (d_out_d_centre) *d_out_d_centre = Eigen::Matrix2d::Identity() - J;
  }
  if (d_out_d_params) {
    d_out_d_params->resize(2, static_cast<Eigen::Index>(k_.size()));
    for (size_t i = 0; i < k_.size(); ++i) {
      const double re = ipow(r, exponents_[i]);
      (*d_out_d_params)(0, i) = u.x * re;
      (*d_out_d_params)(1, i) = u.y * re;
    }
  }
  return centre_ + u * fr;
}

std::optional<double> PolyRR2Model::undistort_radius(double r_d) const {
  if (!(r_d >= 0.0) || !std::isfinite(r_d)) return std::nullopt;
  if (!(r_d < max_distorted_radius())) return std::nullopt;
  return solve_ma_chen_moore_cubic(r_d, params()[0], params()[1], max_ideal_radius());
}

std::optional<double> solve_ma_chen_moore_cubic(double r_d, double k1, double k2, double r_max) {
  using C = std::complex<double>;
  if (!(r_d >= 0.0) || !std::isfinite(r_d)) return std::nullopt;
  if (r_d == 0.0) return 0.0;
  const double y = 1.0;          // s + p s^2 + q s^3 = 1, s = r / r_d
  const double p = k1 * r_d;
  const double q = k2 * r_d * r_d;
  const double s_max = r_max / r_d;
  C roots[3];
  int n_roots = 0;
  const double disc_q0 = 1.0 + 4.0 * p;  // quadratic p s^2 + s - 1 = 0
  const double s0 = disc_q0 >= 0.0 ? 2.0 / (1.0 + std::sqrt(disc_q0)) : 0.0;
  const double g1 = 1.0 + 2.0 * p * s0;  // d/ds (s + p s^2) at s0
  if (std::abs(q) < 1e-5 && disc_q0 >= 0.0 && g1 > 0.1) {
    // Small q: s(q) = s0 + q s1 + q^2 s2 by implicit differentiation of
    // s + p s^2 + q s^3 = 1 at q = 0 (closed form; error O(q^3)).
    const double s1 = -s0 * s0 * s0 / g1;
    const double s2 = -(2.0 * p * s1 * s1 + 6.0 * s0 * s0 * s1) / (2.0 * g1);
    roots[n_roots++] = C(s0 + q * s1 + q * q * s2, 0.0);
  } else {
    const double radicand = 4.0 * q - p * p + 18.0 * p * q * y + 27.0 * y * y * q * q - 4.0 * y * p * p * p;
    const double A = 36.0 * p * q + 108.0 * y * q * q - 8.0 * p * p * p;
    // Either square root gives the same three roots (E1 <-> E2 swap); take the sign that
    // avoids cancellation in E1 (it is ~0 e.g. when p^2 = 3q and the other sign is used).
    C E1;
    if (radicand >= 0.0) {  // one real root: real arithmetic (cube root of a real number)
      const double B = 12.0 * std::sqrt(3.0) * q * std::sqrt(radicand);
      E1 = C(std::cbrt(std::abs(A + B) >= std::abs(A - B) ? A + B : A - B), 0.0);
    } else {  // three real roots: principal cube root of A + iB in polar form (|A + iB| = |A - iB|)
      const double B = 12.0 * std::sqrt(3.0) * q * std::sqrt(-radicand);
      const double mod = std::cbrt(std::sqrt(A * A + B * B)), arg = std::atan2(B, A) / 3.0;
      E1 = C(mod * std::cos(arg), mod * std::sin(arg));
    }
    if (E1 == C(0.0, 0.0)) return std::nullopt;
    // E2 = (p^2 - 3q) / (q E1) = conj(E1) (p^2 - 3q) / (q |E1|^2); products with j written
    // out (std::complex's general * and / guard against inf/nan and are several times slower).
    const C E2 = std::conj(E1) * ((p * p - 3.0 * q) / (q * std::norm(E1)));
    const C a = E1 / (6.0 * q), b = E2 * (2.0 / 3.0), shift(-p / (3.0 * q), 0.0);
    const C d = (a - b) * (std::sqrt(3.0) / 2.0);
    const C jd(-d.imag(), d.real());  // j * (sqrt(3)/2) (a - b)
    roots[n_roots++] = a + b + shift;
    roots[n_roots++] = -(a + b) * 0.5 + shift + jd;
    roots[n_roots++] = -(a + b) * 0.5 + shift - jd;
  }
  // Keep real, non-negative roots inside the valid domain; pick the one closest to r_d (s = 1).
  std::optional<double> best;
  for (int i = 0; i < n_roots; ++i) {
    const C& s = roots[i];
    if (std::abs(s.imag()) > 1e-7 * std::max(1.0, std::abs(s.real()))) continue;
    if (s.real() < 0.0 || !(s.real() <= s_max)) continue;
    if (!best || std::abs(s.real() - 1.0) < std::abs(*best - 1.0)) best = s.real();
  }
  if (!best) return std::nullopt;
  return *best * r_d;
}

}  // namespace decal

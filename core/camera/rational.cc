#include "core/camera/rational.h"

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "core/error.h"

namespace decal {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Vec6 lift(double x, double y) { return (Vec6() << x * x, x * y, y * y, x, y, 1.0).finished(); }

struct Eval {
  Eigen::Vector2d y;    // dehomogenised n, in units of L about c
  Eigen::Vector3d n;
  Vec6 chi;
  Eigen::Matrix<double, 2, 3> dy_dn;
};

// The map in normalised coordinates x = (q_d - c)/L: y = dehomog(A chi(x)).
// J_x = dy/dx (2x2; equals dq_o/dq_d). nullopt where n3 <= 0.
std::optional<Eval> evaluate(const RationalModel::MatrixA& A, const Eigen::Vector2d& x, Eigen::Matrix2d* J_x) {
  Eval e;
  e.chi = lift(x.x(), x.y());
  e.n = A * e.chi;
  if (!(e.n.z() > 0.0)) return std::nullopt;
  const double w = 1.0 / e.n.z();
  e.y = Eigen::Vector2d(e.n.x() * w, e.n.y() * w);
  e.dy_dn << w, 0.0, -e.n.x() * w * w, 0.0, w, -e.n.y() * w * w;
  if (J_x) {
    Eigen::Matrix<double, 6, 2> dchi;
    dchi << 2 * x.x(), 0.0, x.y(), x.x(), 0.0, 2 * x.y(), 1.0, 0.0, 0.0, 1.0, 0.0, 0.0;
    *J_x = e.dy_dn * A * dchi;
  }
  return e;
}

}  // namespace

RationalModel::RationalModel() {
  A_.setZero();
  A_(0, 3) = A_(1, 4) = A_(2, 5) = 1.0;
  domain_ = Domain::Pixel;
}

std::vector<std::string> RationalModel::param_names() const {
  std::vector<std::string> n;
  for (int r = 1; r <= 3; ++r)
    for (int c = 1; c <= 6; ++c) n.push_back("a" + std::to_string(r) + std::to_string(c));
  return n;
}

std::vector<double> RationalModel::params() const { return std::vector<double>(A_.data(), A_.data() + 18); }

void RationalModel::set_params(const std::vector<double>& p) {
  if (p.size() != 18) throw InputError("rational model takes 18 parameters (3x6 matrix A)");
  MatrixA A;
  for (int i = 0; i < 18; ++i) A.data()[i] = p[i];
  set_A(A);
}

void RationalModel::set_A(const MatrixA& A) {
  A_ = A;
  rmax_pixel_.reset();
  rmax_normalized_.reset();
}

double RationalModel::valid_radius() const {
  // computed when first asked (a scan of 180 rays): models are built and re-parametrised far
  // more often than their domain is asked for
  std::optional<double>& r = domain() == Domain::Pixel ? rmax_pixel_ : rmax_normalized_;
  if (!r) r = compute_valid_radius(domain() == Domain::Pixel ? 1000.0 : 1.0);
  return *r;
}

double RationalModel::compute_valid_radius(double L) const {
  // Polar scan in units of L: on each ray, the first radius where n3 <= 0, det J <= 0 or
  // e^T J e <= 0; then bisection on that ray. The disc is the minimum over the rays.
  const int kRays = 180;
  const double kFar = 3.0;  // in units of L
  double rmin = kFar;
  auto ok = [&](double r, const Eigen::Vector2d& e) {
    Eigen::Matrix2d J;
    if (!evaluate(A_, r * e, &J)) return false;
    return J.determinant() > 0.0 && e.dot(J * e) > 0.0;
  };
  for (int k = 0; k < kRays; ++k) {
    const double phi = 2.0 * M_PI * k / kRays;
    const Eigen::Vector2d e(std::cos(phi), std::sin(phi));
    double prev = 0.0;
    if (!ok(0.0, e)) return 0.0;
    for (double r = 0.01; r < rmin; r += 0.01) {
      if (!ok(r, e)) {
        double lo = prev, hi = r;
        for (int i = 0; i < 60; ++i) {
          const double mid = 0.5 * (lo + hi);
          (ok(mid, e) ? lo : hi) = mid;
        }
        rmin = std::min(rmin, lo);
        break;
      }
      prev = r;
    }
  }
  return rmin >= kFar ? std::numeric_limits<double>::infinity() : rmin * L;
}

std::optional<cv::Point2d> RationalModel::undistort_unchecked(const cv::Point2d& q_d, Eigen::Matrix2d* J) const {
  const double L = norm_length();
  const Eigen::Vector2d x((q_d.x - centre_.x) / L, (q_d.y - centre_.y) / L);
  auto e = evaluate(A_, x, J);
  if (!e) return std::nullopt;
  return cv::Point2d(centre_.x + L * e->y.x(), centre_.y + L * e->y.y());
}

std::optional<cv::Point2d> RationalModel::undistort_with_jacobians(const cv::Point2d& q_d,
                                                                   Eigen::Matrix2d* d_qo_d_qd,
                                                                   Matrix2Xd* d_qo_d_params,
                                                                   Eigen::Matrix2d* d_qo_d_centre) const {
  const double L = norm_length();
  const Eigen::Vector2d x((q_d.x - centre_.x) / L, (q_d.y - centre_.y) / L);
  if (!(x.norm() * L < valid_radius())) return std::nullopt;
  Eigen::Matrix2d J;
  auto e = evaluate(A_, x, &J);
  if (!e) return std::nullopt;
  if (d_qo_d_qd) *d_qo_d_qd = J;
  if (d_qo_d_centre) *d_qo_d_centre = Eigen::Matrix2d::Identity() - J;
  if (d_qo_d_params) {
    d_qo_d_params->resize(2, 18);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 6; ++k) d_qo_d_params->col(6 * j + k) = L * e->dy_dn.col(j) * e->chi(k);
  }
  return cv::Point2d(centre_.x + L * e->y.x(), centre_.y + L * e->y.y());
}

std::optional<cv::Point2d> RationalModel::undistort(const cv::Point2d& q_d) const {
  return undistort_with_jacobians(q_d, nullptr, nullptr, nullptr);
}

std::optional<cv::Point2d> RationalModel::distort(const cv::Point2d& q_o) const {
  const double L = norm_length();
  const Eigen::Vector2d target((q_o.x - centre_.x) / L, (q_o.y - centre_.y) / L);
  if (!target.allFinite()) return std::nullopt;
  const double rvalid = valid_radius() / L;
  const double rcap = std::isfinite(rvalid) ? rvalid * (1.0 - 1e-9) : 3.0;
  // 1. Radial bracket along the ray of the target: the projection of y(r e) on e is
  //    increasing in r inside the valid disc (e^T J e > 0), so bisect for |target|.
  const double rt = target.norm();
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  if (rt > 0.0) {
    const Eigen::Vector2d e = target / rt;
    auto f = [&](double r) {
      auto ev = evaluate(A_, r * e, nullptr);
      return ev ? ev->y.dot(e) - rt : std::numeric_limits<double>::infinity();
    };
    double lo = 0.0, hi = rcap;
    if (f(hi) < 0.0) {
      // not reached on the target's own ray: the map is not radial, the point may lie off it
      // (near 90 degrees, where the target runs far out); Newton starts at the disc's edge
      lo = hi;
    }
    for (int i = 0; i < 60 && lo < hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < 0.0 ? lo : hi) = mid;
    }
    x = 0.5 * (lo + hi) * e;
  }
  // 2. Damped Newton on y(x) = target in 2-D, staying inside the valid disc.
  Eigen::Matrix2d J;
  auto ev = evaluate(A_, x, &J);
  if (!ev) return std::nullopt;
  double res = (ev->y - target).norm();
  const double tol = 1e-11 / L;  // 1e-11 in the domain's units
  for (int it = 0; it < 100 && res > tol; ++it) {
    const Eigen::Vector2d step = J.partialPivLu().solve(target - ev->y);
    double t = 1.0;
    bool improved = false;
    for (int h = 0; h < 30; ++h, t *= 0.5) {
      const Eigen::Vector2d xn = x + t * step;
      if (!(xn.norm() < rcap)) continue;
      Eigen::Matrix2d Jn;
      auto en = evaluate(A_, xn, &Jn);
      if (!en) continue;
      const double rn = (en->y - target).norm();
      if (rn < res) { x = xn; J = Jn; ev = en; res = rn; improved = true; break; }
    }
    if (!improved) break;
  }
  // 1e-9 px, or where the target lies many L out (a ray near 90 degrees, q_o ~ 1e5 px) the
  // rounding of y there: 1e-13 of |target|, still < 1e-9 px at the distorted point
  if (!(res * L <= 1e-9 || res <= 1e-13 * rt) || !(x.norm() * L < valid_radius())) return std::nullopt;
  return cv::Point2d(centre_.x + L * x.x(), centre_.y + L * x.y());
}

}  // namespace decal

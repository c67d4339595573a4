#include "core/sim/true_lens.h"

#include <algorithm>
#include <cmath>

namespace decal {

namespace {

constexpr double kPi = 3.14159265358979323846;

double kb_slope(const cv::Vec4d& k, double t) {
  const double t2 = t * t;
  return 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
}

// Tangential decentring T(m) and its Jacobian.
cv::Point2d decentre(const cv::Vec2d& p, const cv::Point2d& m) {
  const double r2 = m.x * m.x + m.y * m.y;
  return {m.x + 2 * p[0] * m.x * m.y + p[1] * (r2 + 2 * m.x * m.x),
          m.y + p[0] * (r2 + 2 * m.y * m.y) + 2 * p[1] * m.x * m.y};
}

// T^-1 by Newton's method from m' itself (T is close to the identity for real p1, p2).
std::optional<cv::Point2d> recentre(const cv::Vec2d& p, const cv::Point2d& mt) {
  cv::Point2d m = mt;
  for (int it = 0; it < 50; ++it) {
    const cv::Point2d e = decentre(p, m) - mt;
    if (std::hypot(e.x, e.y) <= 1e-15 * (1 + std::hypot(mt.x, mt.y))) return m;
    const double a = 1 + 2 * p[0] * m.y + 6 * p[1] * m.x, b = 2 * p[0] * m.x + 2 * p[1] * m.y;
    const double d = 1 + 6 * p[0] * m.y + 2 * p[1] * m.x, det = a * d - b * b;
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    m -= cv::Point2d((d * e.x - b * e.y) / det, (a * e.y - b * e.x) / det);
  }
  const cv::Point2d e = decentre(p, m) - mt;
  if (std::hypot(e.x, e.y) <= 1e-12 * (1 + std::hypot(mt.x, mt.y))) return m;
  return std::nullopt;
}

double angle_off_axis(const cv::Vec3d& v) { return std::atan2(std::hypot(v[0], v[1]), v[2]); }

// The decentred-fisheye lens's non-radial step N(v) on the angle plane and its Jacobian's
// determinant (true_lens.h).
cv::Point2d nonradial(const cv::Vec2d& p, const cv::Vec4d& s, const cv::Point2d& v, double* det = nullptr) {
  const double a = v.x, b = v.y, r2 = a * a + b * b;
  if (det) {
    const double gx = 2 * s[0] + 4 * s[1] * r2, gy = 2 * s[2] + 4 * s[3] * r2;
    const double j00 = 1 + 2 * p[0] * b + 6 * p[1] * a + gx * a, j01 = 2 * p[0] * a + 2 * p[1] * b + gx * b;
    const double j10 = 2 * p[0] * a + 2 * p[1] * b + gy * a, j11 = 1 + 6 * p[0] * b + 2 * p[1] * a + gy * b;
    *det = j00 * j11 - j01 * j10;
  }
  return {a + 2 * p[0] * a * b + p[1] * (r2 + 2 * a * a) + s[0] * r2 + s[1] * r2 * r2,
          b + p[0] * (r2 + 2 * b * b) + 2 * p[1] * a * b + s[2] * r2 + s[3] * r2 * r2};
}

// N^-1 by Newton's method from v' itself, the Jacobian by central differences of N (a
// polynomial, so steps of 1e-7 leave ~1e-14 error in it; the iteration's fixed point is exact).
std::optional<cv::Point2d> nonradial_inverse(const cv::Vec2d& p, const cv::Vec4d& s, const cv::Point2d& vt) {
  cv::Point2d v = vt;
  const double tol = 1e-15 * (1 + std::hypot(vt.x, vt.y));
  for (int it = 0; it < 60; ++it) {
    const cv::Point2d e = nonradial(p, s, v) - vt;
    if (std::hypot(e.x, e.y) <= tol) return v;
    const double h = 1e-7;
    const cv::Point2d cx = (nonradial(p, s, v + cv::Point2d(h, 0)) - nonradial(p, s, v - cv::Point2d(h, 0))) / (2 * h);
    const cv::Point2d cy = (nonradial(p, s, v + cv::Point2d(0, h)) - nonradial(p, s, v - cv::Point2d(0, h))) / (2 * h);
    const double det = cx.x * cy.y - cy.x * cx.y;
    if (!(det > 0)) return std::nullopt;
    v -= cv::Point2d((cy.y * e.x - cy.x * e.y) / det, (cx.x * e.y - cx.y * e.x) / det);
  }
  const cv::Point2d e = nonradial(p, s, v) - vt;
  if (std::hypot(e.x, e.y) <= 1e3 * tol) return v;
  return std::nullopt;
}


// theta in [0, top] with theta_d(theta) = rd (theta_d increasing there): Newton's steps kept
// inside a shrinking bracket.
double kb_inverse(const cv::Vec4d& kb, double top, double rd) {
  double lo = 0, hi = top, t = std::min(rd, top);
  for (int it = 0; it < 100; ++it) {
    const double f = kb_theta_d(kb, t) - rd;
    (f > 0 ? hi : lo) = t;
    if (std::abs(f) <= 1e-16 * (1 + rd)) break;
    double next = t - f / kb_slope(kb, t);
    if (!(next > lo && next < hi)) next = (lo + hi) / 2;
    if (next == t) break;
    t = next;
  }
  return t;
}

}  // namespace

double kb_theta_d(const cv::Vec4d& k, double t) {
  const double t2 = t * t;
  return t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

double kb_max_theta(const cv::Vec4d& k) {
  constexpr int kSteps = 3600;  // 0.05 deg; then bisection on the slope's sign change
  double prev = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double t = kPi * i / kSteps;
    if (!(kb_slope(k, t) > 0)) {
      double lo = prev, hi = t;
      for (int b = 0; b < 60; ++b) {
        const double mid = (lo + hi) / 2;
        (kb_slope(k, mid) > 0 ? lo : hi) = mid;
      }
      return lo;
    }
    prev = t;
  }
  return kPi;
}

double TrueLens::kb_domain() const {
  if (!(domain_kb_ == kb)) {
    domain_ = kb_max_theta(kb);
    domain_kb_ = kb;
  }
  return domain_;
}

LensCamera TrueLens::mapping_camera() const {
  LensCamera c;
  c.lens = lens;
  c.K = cv::Matx33d(fx, skew, cx, 0, fy, cy, 0, 0, 1);
  c.centre = centre;
  return c;
}

double TrueLens::reach() const {
  double law = kPi;
  if (lens == Lens::KannalaBrandt || lens == Lens::DecentredFisheye) {
    law = kb_domain();
  } else if (lens == Lens::DoubleSphere) {
    const double w1 = alpha <= 0.5 ? alpha / (1 - alpha) : (1 - alpha) / alpha;
    const double w2 = (w1 + xi) / std::sqrt(2 * w1 * xi + xi * xi + 1);
    law = std::acos(std::clamp(-w2, -1.0, 1.0));
  } else {
    law = kPi / 2;  // pin-hole based: z > 0
  }
  return std::min(law, max_incidence);
}

std::optional<cv::Point2d> TrueLens::project(const cv::Vec3d& v) const {
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return std::nullopt;
  const double theta = angle_off_axis(v);
  if (theta > max_incidence) return std::nullopt;
  const bool decentred = tangential != cv::Vec2d(0, 0);
  cv::Point2d m, c(cx, cy);
  if (lens == Lens::KannalaBrandt) {
    if (theta > kb_domain()) return std::nullopt;
    const double rho = std::hypot(v[0], v[1]);
    const double s = rho > 0 ? kb_theta_d(kb, theta) / rho : 0;
    m = {v[0] * s, v[1] * s};
  } else if (lens == Lens::DecentredFisheye) {
    const auto md = decentred_project(v);
    if (!md) return std::nullopt;
    m = *md;
  } else if (lens == Lens::DoubleSphere) {
    const double d1 = cv::norm(v);
    const double zs = xi * d1 + v[2];
    const double d2 = std::sqrt(v[0] * v[0] + v[1] * v[1] + zs * zs);
    const double w1 = alpha <= 0.5 ? alpha / (1 - alpha) : (1 - alpha) / alpha;
    const double w2 = (w1 + xi) / std::sqrt(2 * w1 * xi + xi * xi + 1);
    if (!(v[2] > -w2 * d1)) return std::nullopt;
    const double den = alpha * d2 + (1 - alpha) * zs;
    if (!(den > 0)) return std::nullopt;
    m = {v[0] / den, v[1] / den};
  } else {
    const LensCamera cam = mapping_camera();
    const auto q = cam.project({v[0], v[1], v[2]});
    if (!q || !decentred) return q;
    c = centre;
    const double y = (q->y - c.y) / fy;
    m = {(q->x - c.x - skew * y) / fx, y};
  }
  if (decentred) m = decentre(tangential, m);
  return cv::Point2d(c.x + fx * m.x + skew * m.y, c.y + fy * m.y);
}

std::optional<cv::Vec3d> TrueLens::unproject(const cv::Point2d& q) const {
  if (!std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
  const cv::Point2d c = is_mapping_lens(lens) ? centre : cv::Point2d(cx, cy);
  const double my = (q.y - c.y) / fy;
  cv::Point2d m((q.x - c.x - skew * my) / fx, my);
  if (tangential != cv::Vec2d(0, 0)) {
    const auto r = recentre(tangential, m);
    if (!r) return std::nullopt;
    m = *r;
  }
  cv::Vec3d v;
  if (lens == Lens::KannalaBrandt) {
    const double rd = std::hypot(m.x, m.y), top = kb_domain();
    if (rd > kb_theta_d(kb, top)) return std::nullopt;
    const double t = kb_inverse(kb, top, rd);
    const double s = rd > 0 ? std::sin(t) / rd : 0;
    v = {m.x * s, m.y * s, std::cos(t)};
  } else if (lens == Lens::DecentredFisheye) {
    const auto r = decentred_unproject(m);
    if (!r) return std::nullopt;
    v = *r;
  } else if (lens == Lens::DoubleSphere) {
    const double r2 = m.x * m.x + m.y * m.y;
    if (alpha > 0.5 && !(r2 <= 1 / (2 * alpha - 1))) return std::nullopt;
    const double mz = (1 - alpha * alpha * r2) / (alpha * std::sqrt(1 - (2 * alpha - 1) * r2) + 1 - alpha);
    const double k = (mz * xi + std::sqrt(mz * mz + (1 - xi * xi) * r2)) / (mz * mz + r2);
    v = {k * m.x, k * m.y, k * mz - xi};
    v /= cv::norm(v);
  } else {
    const LensCamera cam = mapping_camera();
    const cv::Point2d qd(c.x + fx * m.x + skew * m.y, c.y + fy * m.y);
    const auto qu = cam.undistort(tangential != cv::Vec2d(0, 0) ? qd : q);
    if (!qu) return std::nullopt;
    const double y = (qu->y - cy) / fy;
    const double x = (qu->x - cx - skew * y) / fx;
    v = cv::Vec3d(x, y, 1) / std::sqrt(x * x + y * y + 1);
  }
  if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) return std::nullopt;
  if (angle_off_axis(v) > reach()) return std::nullopt;
  return v;
}

std::optional<cv::Point2d> TrueLens::decentred_project(const cv::Vec3d& v) const {
  const double rho = std::hypot(v[0], v[1]), theta = angle_off_axis(v);
  const cv::Point2d a = rho > 0 ? cv::Point2d(v[0], v[1]) * (theta / rho) : cv::Point2d(0, 0);
  if (!(rho > 0) && v[2] < 0) return std::nullopt;  // straight behind: no direction in the plane
  double det = 0;
  const cv::Point2d w = nonradial(decentring, thin_prism, a, &det);
  const double tw = std::hypot(w.x, w.y);
  if (!(det > 0) || !(tw < kb_domain())) return std::nullopt;
  const double s = tw > 0 ? kb_theta_d(kb, tw) / tw : 1.0;
  return w * s;
}

std::optional<cv::Vec3d> TrueLens::decentred_unproject(const cv::Point2d& m) const {
  const double rd = std::hypot(m.x, m.y), top = kb_domain();
  if (!(rd < kb_theta_d(kb, top))) return std::nullopt;
  const double tw = kb_inverse(kb, top, rd);
  const cv::Point2d w = rd > 0 ? m * (tw / rd) : cv::Point2d(0, 0);
  const auto a = nonradial_inverse(decentring, thin_prism, w);
  if (!a) return std::nullopt;
  double det = 0;
  nonradial(decentring, thin_prism, *a, &det);
  const double theta = std::hypot(a->x, a->y);
  if (!(det > 0) || !(theta <= kPi)) return std::nullopt;
  const double s = theta > 0 ? std::sin(theta) / theta : 0;
  return cv::Vec3d(a->x * s, a->y * s, std::cos(theta));
}

}  // namespace decal

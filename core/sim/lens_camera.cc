#include "core/sim/lens_camera.h"

#include <cmath>

namespace decal {

namespace {
// A^-1 (q - c) and c + A m for A = [fx s; 0 fy].
cv::Point2d to_normalised(const cv::Matx33d& K, const cv::Point2d& c, const cv::Point2d& q) {
  const double y = (q.y - c.y) / K(1, 1);
  return {(q.x - c.x - K(0, 1) * y) / K(0, 0), y};
}
cv::Point2d to_pixel(const cv::Matx33d& K, const cv::Point2d& c, const cv::Point2d& m) {
  return {c.x + K(0, 0) * m.x + K(0, 1) * m.y, c.y + K(1, 1) * m.y};
}
}  // namespace

std::optional<cv::Point2d> LensCamera::distort(const cv::Point2d& q_u) const {
  if (!std::isfinite(q_u.x) || !std::isfinite(q_u.y)) return std::nullopt;
  if (lens == Lens::Rectilinear) return q_u;  // R(atan rho) = rho: identity, kept exact
  const cv::Point2d m_u = to_normalised(K, centre, q_u);
  const double rho_u = std::hypot(m_u.x, m_u.y);
  if (rho_u == 0) return centre;
  const auto rho_d = lens_radius(lens, 1.0, std::atan(rho_u));
  if (!rho_d) return std::nullopt;
  return to_pixel(K, centre, m_u * (*rho_d / rho_u));
}

std::optional<cv::Point2d> LensCamera::undistort(const cv::Point2d& q_d) const {
  if (!std::isfinite(q_d.x) || !std::isfinite(q_d.y)) return std::nullopt;
  if (lens == Lens::Rectilinear) return q_d;
  const cv::Point2d m_d = to_normalised(K, centre, q_d);
  const double rho_d = std::hypot(m_d.x, m_d.y);
  if (rho_d == 0) return centre;
  const auto theta = lens_angle(lens, 1.0, rho_d);
  constexpr double kHalfPi = 1.57079632679489661923;
  if (!theta || !(*theta < kHalfPi)) return std::nullopt;
  return to_pixel(K, centre, m_d * (std::tan(*theta) / rho_d));
}

std::optional<cv::Point2d> LensCamera::ideal_pixel(const cv::Point3d& X) const {
  if (!(X.z > 0)) return std::nullopt;
  const double x = X.x / X.z, y = X.y / X.z;
  return cv::Point2d(K(0, 0) * x + K(0, 1) * y + K(0, 2), K(1, 1) * y + K(1, 2));
}

std::optional<cv::Point2d> LensCamera::project(const cv::Point3d& X) const {
  const auto q_u = ideal_pixel(X);
  if (!q_u) return std::nullopt;
  return distort(*q_u);
}

}  // namespace decal

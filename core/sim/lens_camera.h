// The simulator's camera: a pin-hole K followed by one of the lens mappings of
// core/sim/lens_mapping.h (Ricolfe-Viala 2013 eq. 22-26) applied radially about a distortion
// centre c that may differ from the principal point (the paper's §IV-A set-up: "images are
// generated according to pin-hole model and distorted using the stereographic projection
// function", centre (315, 267) vs principal point (318, 243)).
//
//   K = [fx s cx; 0 fy cy; 0 0 1],  A = [fx s; 0 fy] (K's linear part), R(theta) = the
//   lens mapping with f = 1 (r = tan, 2 tan(./2), identity, 2 sin(./2), sin).
//
//   camera-frame point X (Z > 0)  ->  x   = (X/Z, Y/Z)
//   ideal pin-hole pixel             q_u = K (x, 1)
//   offset from c, normalised        m_u = A^-1 (q_u - c),   rho_u = |m_u|
//   incidence angle seen from c      theta = atan(rho_u)     (the true incidence of X when c = (cx, cy))
//   distorted, normalised            m_d = m_u * R(theta) / rho_u      (m_d = 0 at rho_u = 0)
//   distorted pixel                  q_d = c + A m_d
//
// So q_d = c + A D(A^-1 (q_u - c)) with D(m) = m R(atan|m|)/|m| radial: a Pixel-domain radial
// distortion about centre c (circular in pixels when fx = fy and s = 0) represents it exactly.
// With c = (cx, cy), fx = fy = f and s = 0 the distance of q_d from c is exactly f R(theta) with
// theta the incidence angle of X, i.e. eq. 22-26 with the pixel focal length f. The rectilinear
// lens is the identity: q_d = q_u exactly, for any c. Pixel (0,0) is the centre of the top-left
// pixel.
#pragma once
#include <optional>

#include <opencv2/core.hpp>

#include "core/sim/lens_mapping.h"

namespace decal {

struct LensCamera {
  Lens lens = Lens::Rectilinear;
  cv::Matx33d K = cv::Matx33d::eye();  // K(0,1) is the skew s
  cv::Point2d centre{0, 0};            // distortion centre c, pixels

  // q_u -> q_d. Always defined for finite q_u (theta < pi/2 is inside every lens's domain).
  std::optional<cv::Point2d> distort(const cv::Point2d& q_u) const;
  // q_d -> q_u. std::nullopt where q_d is outside the lens's image (r beyond the mapping's
  // range, e.g. |m_d| > 1 for orthographic) or maps to theta >= pi/2 (no finite pin-hole pixel).
  std::optional<cv::Point2d> undistort(const cv::Point2d& q_d) const;
  // X (camera frame) -> q_u = K x; std::nullopt when Z <= 0.
  std::optional<cv::Point2d> ideal_pixel(const cv::Point3d& X) const;
  // X -> q_d = distort(K x); std::nullopt when Z <= 0.
  std::optional<cv::Point2d> project(const cv::Point3d& X) const;
};

}  // namespace decal

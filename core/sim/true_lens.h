// The simulator's true lens as a map between camera-frame rays and pixels, for every lens law
// `decal simulate` draws (tests and benchmarks measure a calibration against it):
//
//   mapping lenses (rectilinear ... orthographic): core/sim/lens_camera.h, valid for z > 0;
//   kannala-brandt (OpenCV's fisheye law), theta = the ray's angle off the axis (atan2, so
//     valid past 90 deg):   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//                           m = theta_d (x, y) / |(x, y)|;
//   double-sphere (Usenko, Demmel, Cremers 2018, eq. 40-47):
//                           d1 = |X|, d2 = |(x, y, xi d1 + z)|,
//                           m = (x, y) / (alpha d2 + (1 - alpha)(xi d1 + z)),
//                           valid for z > -w2 d1 (eq. 43-45);
//   decentred-fisheye, a lens no radial family holds (a decentred, tilted element): the
//     non-radial part acts on the angle plane v = theta (x, y) / |(x, y)| before the radial
//     kannala-brandt law (k1..k4),
//       v' = v + (2 p1 a b + p2 (r^2 + 2 a^2) + s1 r^2 + s2 r^4,
//                 p1 (r^2 + 2 b^2) + 2 p2 a b + s3 r^2 + s4 r^4),   (a, b) = v, r = |v|,
//       m = theta_d(|v'|) v' / |v'|,
//     valid while |v'| is inside the kannala-brandt law's domain and det(dv'/dv) > 0;
// then, on top of any of them, tangential decentring of the normalised distorted point m
// (OpenCV's p1, p2; for the mapping lenses m = A^-1 (q_d - c) about their distortion centre c):
//     m' = m + (2 p1 x y + p2 (r^2 + 2 x^2), p1 (r^2 + 2 y^2) + 2 p2 x y),  r = |m|,
// and the pixel q = c + A m' with A = [fx skew; 0 fy], c = (cx, cy) for kannala-brandt and
// double-sphere. The lens images rays up to reach() off the axis: the law's own domain (where
// theta_d still grows, for kannala-brandt), capped by max_incidence (a field stop).
#pragma once
#include <cmath>
#include <optional>

#include <opencv2/core.hpp>

#include "core/sim/lens_camera.h"

namespace decal {

struct TrueLens {
  Lens lens = Lens::Rectilinear;
  double fx = 1, fy = 1, cx = 0, cy = 0, skew = 0;
  cv::Point2d centre{0, 0};             // the mapping lenses' distortion centre
  cv::Vec4d kb{0, 0, 0, 0};             // kannala-brandt k1..k4
  double xi = 0, alpha = 0.5;           // double-sphere
  cv::Vec2d tangential{0, 0};           // p1, p2
  cv::Vec2d decentring{0, 0};           // decentred-fisheye: p1, p2 on the angle plane
  cv::Vec4d thin_prism{0, 0, 0, 0};     // decentred-fisheye: s1..s4 on the angle plane
  double max_incidence = 3.14159265358979323846;  // rad, field stop

  // Unit or any-length camera-frame ray -> pixel; nullopt beyond reach() or where the law
  // is undefined.
  std::optional<cv::Point2d> project(const cv::Vec3d& ray) const;
  // Pixel -> unit ray; nullopt outside the lens's image or beyond reach().
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const;
  // The largest angle off the axis the lens images (rad).
  double reach() const;
  // The mapping lenses' pin-hole + radial camera (K, centre); meaningless for the others.
  LensCamera mapping_camera() const;

 private:
  // kb_max_theta(kb), remembered for the kb it was computed for (one object, one thread)
  double kb_domain() const;
  mutable cv::Vec4d domain_kb_{NAN, NAN, NAN, NAN};
  mutable double domain_ = 0;
  // decentred-fisheye: the law without the field stop
  std::optional<cv::Point2d> decentred_project(const cv::Vec3d& v) const;
  std::optional<cv::Vec3d> decentred_unproject(const cv::Point2d& m) const;
};

// kannala-brandt: theta_d(theta), and the first theta in (0, pi] where it stops growing (pi
// when it never does): the law's domain.
double kb_theta_d(const cv::Vec4d& k, double theta);
double kb_max_theta(const cv::Vec4d& k);

}  // namespace decal

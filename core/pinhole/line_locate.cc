#include "core/pinhole/line_locate.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

std::optional<cv::Point2d> ground_point(const Calibration& cal, const Pose& camera_from_world,
                                        const cv::Point2d& pixel) {
  const auto x = cal.unproject(pixel);
  if (!x) return std::nullopt;
  cv::Matx33d R;
  cv::Rodrigues(camera_from_world.rvec, R);
  const cv::Vec3d C = -(R.t() * camera_from_world.tvec);  // camera centre in the world
  const cv::Vec3d d = R.t() * cv::Vec3d(x->x, x->y, 1.0);  // ray direction in the world
  if (!(std::abs(d[2]) > 1e-12 * cv::norm(d))) return std::nullopt;  // parallel to the ground
  const double lambda = -C[2] / d[2];  // > 0: in front of the camera (the ray has Z_c = 1 > 0)
  if (!(lambda > 0)) return std::nullopt;
  return cv::Point2d(C[0] + lambda * d[0], C[1] + lambda * d[1]);
}

LineCorrection locate_line(const Calibration& cal, const LineObservation& o) {
  if (!(cv::norm(o.world_b - o.world_a) > 0)) throw InputError("--world: the two endpoints are the same point");
  const auto a2 = ground_point(cal, o.camera_from_world, o.pixel_a);
  const auto b2 = ground_point(cal, o.camera_from_world, o.pixel_b);
  if (!a2 || !b2)
    throw NumericalError(std::string("the ray of pixel ") + (!a2 ? "A" : "B") +
                         " does not meet the ground plane Z = 0 in front of the camera "
                         "(or the pixel is outside the model's valid domain)");
  const cv::Point2d m = *b2 - *a2, w = o.world_b - o.world_a;
  if (!(cv::norm(m) > 1e-12 * cv::norm(w)))
    throw NumericalError("the two pixels map to the same ground point (zero-length mapped segment)");
  LineCorrection r;
  r.mapped_a = *a2;
  r.mapped_b = *b2;
  // Angle from A2->B2 to A1->B1.
  r.yaw_correction_rad = std::atan2(m.x * w.y - m.y * w.x, m.x * w.x + m.y * w.y);
  const double c = std::cos(r.yaw_correction_rad), s = std::sin(r.yaw_correction_rad);
  auto rot = [&](const cv::Point2d& p) { return cv::Point2d(c * p.x - s * p.y, s * p.x + c * p.y); };
  r.ground_translation = 0.5 * (o.world_a + o.world_b) - rot(0.5 * (*a2 + *b2));
  // Corrected pose: camera_from_world_true = camera_from_world_believed * G^-1.
  cv::Matx33d R;
  cv::Rodrigues(o.camera_from_world.rvec, R);
  const cv::Matx33d Rz(c, -s, 0, s, c, 0, 0, 0, 1);
  const cv::Matx33d Rc = R * Rz.t();
  const cv::Vec3d g(r.ground_translation.x, r.ground_translation.y, 0.0);
  cv::Rodrigues(Rc, r.corrected_camera_from_world.rvec);
  r.corrected_camera_from_world.tvec = o.camera_from_world.tvec - Rc * g;
  const cv::Vec3d C_bel = -(R.t() * o.camera_from_world.tvec);
  const cv::Vec3d C_true = -(Rc.t() * r.corrected_camera_from_world.tvec);
  r.camera_shift = cv::Point2d(C_true[0] - C_bel[0], C_true[1] - C_bel[1]);
  return r;
}

}  // namespace decal

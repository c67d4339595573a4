// decal locate-line (paper 2 section IV): a camera on a ground robot sees a known segment;
// from a believed pose off by up to 10 degrees and 0.5 m, exact pixels give back the true
// yaw, X, Y to 1e-6; degenerate inputs throw.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/camera/registry.h"
#include "core/error.h"
#include "core/pinhole/line_locate.h"

using namespace decal;

namespace {
// Table II model #3 (poly-r-r2) camera of Zhang's data: the analytic inverse is used.
Calibration camera() {
  Calibration cal;
  cal.camera.K = cv::Matx33d(833.6623, 0.2074, 303.9771, 0, 833.6982, 206.5520, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("poly-r-r2", {-0.0215, -0.1565});
  return cal;
}

// camera_from_world of a camera at ground position (x, y), height h, heading psi (rad, in
// the ground plane), pitched down by `tilt` rad.
Pose robot_camera(double x, double y, double h, double psi, double tilt) {
  const cv::Vec3d head(std::cos(psi), std::sin(psi), 0), right(std::sin(psi), -std::cos(psi), 0);
  const cv::Vec3d z = std::cos(tilt) * head + std::sin(tilt) * cv::Vec3d(0, 0, -1);
  const cv::Vec3d xa = right, ya = z.cross(xa);
  const cv::Matx33d R_cw(xa[0], xa[1], xa[2], ya[0], ya[1], ya[2], z[0], z[1], z[2]);
  Pose p;
  cv::Rodrigues(R_cw, p.rvec);
  p.tvec = -(R_cw * cv::Vec3d(x, y, h));
  return p;
}

// camera_from_world * G for the planar motion G = (Rz(theta), (gx, gy, 0)).
Pose times_planar(const Pose& p, double theta, double gx, double gy) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  const cv::Matx33d Rz(std::cos(theta), -std::sin(theta), 0, std::sin(theta), std::cos(theta), 0, 0, 0, 1);
  Pose out;
  cv::Rodrigues(R * Rz, out.rvec);
  out.tvec = R * cv::Vec3d(gx, gy, 0) + p.tvec;
  return out;
}

cv::Point2d camera_centre(const Pose& p) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  const cv::Vec3d C = -(R.t() * p.tvec);
  return {C[0], C[1]};
}
}  // namespace

TEST_CASE("locate-line recovers yaw and position from exact pixels", "[zhang]") {
  const Calibration cal = camera();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const double psi = U(rng) * M_PI;
    const Pose truth = robot_camera(3 * U(rng), 3 * U(rng), 0.5, psi, 25 * M_PI / 180);
    const cv::Point2d C = camera_centre(truth), h(std::cos(psi), std::sin(psi)), r(std::sin(psi), -std::cos(psi));
    LineObservation o;
    o.world_a = C + 1.6 * h - 0.4 * r;
    o.world_b = C + 2.4 * h + 0.5 * r;
    o.pixel_a = *cal.project_board(truth, {o.world_a.x, o.world_a.y, 0});
    o.pixel_b = *cal.project_board(truth, {o.world_b.x, o.world_b.y, 0});
    // Believed pose: world_from_camera_true = G * world_from_camera_believed, so
    // camera_from_world_believed = camera_from_world_true * G.
    const double theta = 10 * M_PI / 180 * U(rng), gx = 0.35 * U(rng), gy = 0.35 * U(rng);
    o.camera_from_world = times_planar(truth, theta, gx, gy);
    const LineCorrection c = locate_line(cal, o);
    INFO("trial " << trial);
    CHECK(c.yaw_correction_rad * 180 / M_PI == Approx(theta * 180 / M_PI).margin(1e-6));
    const cv::Point2d shift = C - camera_centre(o.camera_from_world);
    CHECK(c.camera_shift.x == Approx(shift.x).margin(1e-6));
    CHECK(c.camera_shift.y == Approx(shift.y).margin(1e-6));
    CHECK(std::hypot(shift.x, shift.y) <= 0.5 + 1.0);  // sanity of the set-up
    CHECK(cv::norm(c.corrected_camera_from_world.tvec - truth.tvec) < 1e-6);
    CHECK(cv::norm(c.corrected_camera_from_world.rvec - truth.rvec) < 1e-8);
  }
}

TEST_CASE("locate-line rejects degenerate input", "[zhang]") {
  const Calibration cal = camera();
  LineObservation o;
  // Pitched down 5 degrees: image rows above v ~ 133 look above the horizon.
  o.camera_from_world = robot_camera(0, 0, 0.5, 0, 5 * M_PI / 180);
  o.world_a = {2, 0};
  o.world_b = {2, 0};
  o.pixel_a = {300, 400};
  o.pixel_b = {320, 410};
  CHECK_THROWS_AS(locate_line(cal, o), InputError);
  o.world_b = {2.5, 0.3};
  o.pixel_a = {300, 20};  // above the horizon: the ray goes up
  CHECK_THROWS_WITH(locate_line(cal, o), Catch::Contains("does not meet the ground"));
  o.pixel_a = o.pixel_b;  // both pixels on the same ground point
  CHECK_THROWS_AS(locate_line(cal, o), NumericalError);
  CHECK_FALSE(ground_point(cal, o.camera_from_world, {320, 20}));
  CHECK(ground_point(cal, o.camera_from_world, {320, 400}));
}

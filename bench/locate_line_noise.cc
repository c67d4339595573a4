// Sensitivity of `decal locate-line` to pixel noise for a typical ground-robot geometry:
// Zhang's camera (Table II model #3, poly-r-r2), 0.5 m above the ground, pitched down 25 deg;
// a segment from 1.6 m ahead / 0.4 m left to 2.4 m ahead / 0.5 m right; believed pose off by up
// to 10 deg and 0.35 m per axis. Gaussian noise of SIGMA px per pixel coordinate.
// Prints RMS and max errors of yaw (deg) and camera X, Y (m) over N trials.
// Usage: locate_line_noise [SIGMA=0.5] [N=10000]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/camera/registry.h"
#include "core/pinhole/line_locate.h"

using namespace decal;

int main(int argc, char** argv) {
  const double sigma = argc > 1 ? std::atof(argv[1]) : 0.5;
  const int n = argc > 2 ? std::atoi(argv[2]) : 10000;
  Calibration cal;
  cal.camera.K = cv::Matx33d(833.6623, 0.2074, 303.9771, 0, 833.6982, 206.5520, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("poly-r-r2", {-0.0215, -0.1565});
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N(0, sigma);
  double s_yaw = 0, s_x = 0, s_y = 0, m_yaw = 0, m_x = 0, m_y = 0;
  for (int t = 0; t < n; ++t) {
    // True camera at the origin heading +X, pitched down 25 deg, 0.5 m high.
    const double tilt = 25 * M_PI / 180;
    const cv::Vec3d z(std::cos(tilt), 0, -std::sin(tilt)), x(0, -1, 0), y = z.cross(x);
    const cv::Matx33d R(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    Pose truth;
    cv::Rodrigues(R, truth.rvec);
    truth.tvec = -(R * cv::Vec3d(0, 0, 0.5));
    LineObservation o;
    o.world_a = {1.6, 0.4};
    o.world_b = {2.4, -0.5};
    o.pixel_a = *cal.project_board(truth, {o.world_a.x, o.world_a.y, 0}) + cv::Point2d(N(rng), N(rng));
    o.pixel_b = *cal.project_board(truth, {o.world_b.x, o.world_b.y, 0}) + cv::Point2d(N(rng), N(rng));
    const double th = 10 * M_PI / 180 * U(rng), gx = 0.35 * U(rng), gy = 0.35 * U(rng);
    const cv::Matx33d Rz(std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th), 0, 0, 0, 1);
    cv::Rodrigues(R * Rz, o.camera_from_world.rvec);
    o.camera_from_world.tvec = R * cv::Vec3d(gx, gy, 0) + truth.tvec;
    const LineCorrection c = locate_line(cal, o);
    // Errors of the corrected camera centre and heading against the truth (centre (0,0)).
    cv::Matx33d Rc;
    cv::Rodrigues(c.corrected_camera_from_world.rvec, Rc);
    const cv::Vec3d C = -(Rc.t() * c.corrected_camera_from_world.tvec);
    const double e_yaw = (c.yaw_correction_rad - th) * 180 / M_PI, e_x = C[0], e_y = C[1];
    s_yaw += e_yaw * e_yaw, s_x += e_x * e_x, s_y += e_y * e_y;
    m_yaw = std::max(m_yaw, std::abs(e_yaw)), m_x = std::max(m_x, std::abs(e_x)), m_y = std::max(m_y, std::abs(e_y));
  }
  std::printf("noise %.3g px, %d trials: yaw error RMS %.4f deg (max %.4f); X RMS %.2f mm (max %.2f); "
              "Y RMS %.2f mm (max %.2f)\n",
              sigma, n, std::sqrt(s_yaw / n), m_yaw, 1e3 * std::sqrt(s_x / n), 1e3 * m_x, 1e3 * std::sqrt(s_y / n),
              1e3 * m_y);
  return 0;
}

// Synthetic plane-based calibration data for the zhang tests: a known K, a Normalized
// domain distortion model and board poses; corners projected exactly, plus optional
// Gaussian pixel noise from a fixed seed (std::mt19937 + Box-Muller of our own, so the
// numbers do not depend on the standard library's distributions).
#pragma once
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal::test {

struct Synthetic {
  Board board;
  Observations obs;
  std::vector<Pose> poses;
};

inline double gauss(std::mt19937& rng) {
  const double u1 = (rng() + 1.0) / 4294967297.0, u2 = (rng() + 1.0) / 4294967297.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// A 10x8 board of 30 mm squares seen in `n` views tilted by up to ~40 degrees about
// varied axes, about 0.5-0.7 m away, centred on the optical axis.
inline std::vector<Pose> synthetic_poses(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Pose> poses;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n + 0.3 * gauss(rng) * 0.2;
    const double tilt = (25.0 + 12.0 * ((i % 3) - 1)) * M_PI / 180.0;
    Pose p;
    p.rvec = cv::Vec3d(tilt * std::cos(a), tilt * std::sin(a), 0.2 * gauss(rng) * 0.3);
    cv::Matx33d R;
    cv::Rodrigues(p.rvec, R);
    const cv::Vec3d centre_board(135, 105, 0);  // board centre
    const double z = 550 + 60 * gauss(rng) * 0.5;
    p.tvec = cv::Vec3d(10 * gauss(rng), 10 * gauss(rng), z) - R * centre_board;
    poses.push_back(p);
  }
  return poses;
}

inline Synthetic make_synthetic(const Calibration& cam, const std::vector<Pose>& poses, double noise_px,
                                unsigned seed) {
  Synthetic s;
  s.board = make_uniform_board(10, 8, 30.0, "mm");
  s.poses = poses;
  s.obs.width = 10;
  s.obs.height = 8;
  std::mt19937 rng(seed);
  for (size_t v = 0; v < poses.size(); ++v) {
    View view;
    view.name = "img" + std::to_string(v) + ".png";
    for (const auto& P : s.board.points) {
      auto q = cam.project_board(poses[v], P);
      if (!q) throw std::runtime_error("synthetic corner not projectable");
      view.points.push_back(*q + cv::Point2d(noise_px * gauss(rng), noise_px * gauss(rng)));
      view.weights.push_back(1.0);
    }
    s.obs.views.push_back(view);
  }
  return s;
}

}  // namespace decal::test

#include "core/calibrate/coverage.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace decal {

namespace {

// Whether some pixel of cell (i, k) (its centre or one of 8 points around it) has a ray that
// projects: past a fisheye's image circle none has.
bool cell_has_projection(const Calibration& cal, int i, int k) {
  const int W = cal.camera.image_width, H = cal.camera.image_height;
  for (double fy : {0.5, 0.05, 0.95})
    for (double fx : {0.5, 0.05, 0.95}) {
      const cv::Point2d q((i + fx) * W / kCoverageGrid - 0.5, (k + fy) * H / kCoverageGrid - 0.5);
      const auto v = cal.unproject_ray(q);
      if (v && cal.project(cv::Point3d((*v)[0], (*v)[1], (*v)[2]))) return true;
    }
  return false;
}

}  // namespace

void fill_coverage(Calibration& cal, const Board& board, const Observations& obs) {
  const int W = cal.camera.image_width, H = cal.camera.image_height;
  if (W <= 0 || H <= 0 || cal.poses.size() != obs.views.size()) return;
  std::vector<char> hit(kCoverageGrid * kCoverageGrid, 0);
  double lo = 180, hi = -1;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    cv::Matx33d R;
    cv::Rodrigues(cal.poses[v].rvec, R);
    for (int j = 0; j < board.size(); ++j) {
      const double w = cal.used_weights.size() == obs.views.size() ? cal.used_weights[v][j] : obs.views[v].weights[j];
      if (!(w > 0)) continue;
      const cv::Point2d q = obs.views[v].points[j];
      const int i = std::clamp(static_cast<int>(std::floor((q.x + 0.5) * kCoverageGrid / W)), 0, kCoverageGrid - 1);
      const int k = std::clamp(static_cast<int>(std::floor((q.y + 0.5) * kCoverageGrid / H)), 0, kCoverageGrid - 1);
      hit[k * kCoverageGrid + i] = 1;
      const cv::Point3d P = cal.board_warp.apply(board.points[j]);
      const cv::Vec3d X = R * cv::Vec3d(P.x, P.y, P.z) + cal.poses[v].tvec;
      const double deg = std::atan2(std::hypot(X[0], X[1]), X[2]) * 180 / M_PI;
      lo = std::min(lo, deg);
      hi = std::max(hi, deg);
    }
  }
  if (hi < 0) return;
  int cells = 0;  // with a projection (a cell holding a corner has one)
  for (int k = 0; k < kCoverageGrid; ++k)
    for (int i = 0; i < kCoverageGrid; ++i) cells += hit[k * kCoverageGrid + i] || cell_has_projection(cal, i, k);
  cal.imager_coverage = std::count(hit.begin(), hit.end(), 1) / double(cells);
  cal.incidence_range_deg = cv::Vec2d(lo, hi);
}

}  // namespace decal

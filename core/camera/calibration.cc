#include "core/camera/calibration.h"

#include <cmath>
#include <ctime>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

std::optional<cv::Point2d> Calibration::project_board(const Pose& pose, const cv::Point3d& P) const {
  cv::Matx33d R;
  cv::Rodrigues(pose.rvec, R);
  const cv::Point3d Pw = board_warp.apply(P);
  const cv::Vec3d X = R * cv::Vec3d(Pw.x, Pw.y, Pw.z) + pose.tvec;
  return project(cv::Point3d(X[0], X[1], X[2]));
}

std::vector<std::optional<cv::Point2d>> Calibration::project_board_points(const Pose& pose,
                                                                          const std::vector<cv::Point3d>& P) const {
  cv::Matx33d R;
  cv::Rodrigues(pose.rvec, R);
  std::vector<std::optional<cv::Point2d>> out;
  out.reserve(P.size());
  for (const auto& p0 : P) {
    const cv::Point3d p = board_warp.apply(p0);
    const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + pose.tvec;
    out.push_back(project(cv::Point3d(X[0], X[1], X[2])));
  }
  return out;
}

void fill_reprojection_stats(Calibration& cal, const Board& board, const Observations& obs) {
  cal.per_view_rms.clear();
  cal.used_weights.clear();
  for (const auto& view : obs.views) cal.used_weights.push_back(view.weights);
  double total = 0;
  int n_total = 0;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    double s = 0;
    int n = 0;
    const auto projected = cal.project_board_points(cal.poses[v], board.points);
    for (int j = 0; j < board.size(); ++j) {
      if (!obs.views[v].present(j)) continue;
      const auto& q = projected[j];
      if (!q) throw NumericalError("view '" + obs.views[v].name + "': a corner does not project through the fitted model");
      const cv::Point2d e = *q - obs.views[v].points[j];
      s += e.dot(e);
      ++n;
    }
    cal.per_view_rms.push_back(n ? std::sqrt(s / n) : 0.0);
    total += s;
    n_total += n;
  }
  cal.rms = n_total ? std::sqrt(total / n_total) : 0.0;
  cal.used_points = n_total;
}

void echo_inputs(Calibration& cal, const Board& board, cv::Size image_size) {
  cal.camera.image_width = image_size.width;
  cal.camera.image_height = image_size.height;
  cal.board_width = board.width;
  cal.board_height = board.height;
  cal.square_size = board.spacing;
  cal.length_unit = board.unit;
}

std::string local_time_text() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%a %b %d %H:%M:%S %Y", &tm);
  return buf;
}

}  // namespace decal

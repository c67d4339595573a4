#include "core/pinhole/board_match.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

// Per view: RMS of the homography's residuals over the RMS distance of the corners from their mean.
void refuse_board_mismatch(const Board& board, const Observations& obs) {
  for (const View& v : obs.views) {
    std::vector<cv::Point2d> p, q;
    for (int i = 0; i < board.size(); ++i)
      if (v.present(i)) {
        p.emplace_back(board.points[i].x, board.points[i].y);
        q.push_back(v.points[i]);
      }
    if (p.size() < 4) continue;
    const cv::Mat H = cv::findHomography(p, q, 0);
    cv::Point2d mean(0, 0);
    for (const auto& x : q) mean += x * (1.0 / q.size());
    double extent = 0, residual = 0;
    std::vector<cv::Point2d> mapped;
    if (!H.empty()) cv::perspectiveTransform(p, mapped, H);
    for (size_t k = 0; k < q.size(); ++k) {
      extent += (q[k] - mean).dot(q[k] - mean);
      residual += mapped.empty() ? (q[k] - mean).dot(q[k] - mean) : (q[k] - mapped[k]).dot(q[k] - mapped[k]);
    }
    const double ratio = std::sqrt(residual / std::max(extent, 1e-300));
    if (ratio > kMaxBoardMismatch) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.0f %%", 100 * ratio);
      throw InputError("image '" + v.name + "': the corners do not match the " + std::to_string(board.width) + "x" +
                       std::to_string(board.height) + " board (a homography leaves " + buf +
                       " of their extent; wrong --board or --object-points, or corners not in board order?)");
    }
  }
}

}  // namespace decal

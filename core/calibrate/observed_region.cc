#include "core/calibrate/observed_region.h"

#include <opencv2/imgproc.hpp>

namespace decal {

bool ObservedRegion::contains(const cv::Point2d& q) const {
  if (hull.size() < 3) return false;
  return cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(q.x), static_cast<float>(q.y)), false) >= 0;
}

double ObservedRegion::area_px2() const { return hull.size() < 3 ? 0.0 : cv::contourArea(hull); }

ObservedRegion observed_region(const std::vector<Observations>& sets) {
  std::vector<cv::Point2f> pts;
  for (const Observations& obs : sets)
    for (const View& v : obs.views)
      for (size_t i = 0; i < v.points.size(); ++i)
        if (v.present(static_cast<int>(i)))
          pts.emplace_back(static_cast<float>(v.points[i].x), static_cast<float>(v.points[i].y));
  ObservedRegion r;
  if (pts.size() >= 3) cv::convexHull(pts, r.hull, /*clockwise=*/false);
  return r;
}

std::vector<bool> cells_inside(const ImagerGrid& grid, const ObservedRegion& region) {
  std::vector<bool> in(grid.q.size());
  for (size_t i = 0; i < grid.q.size(); ++i) in[i] = region.contains(grid.q[i]);
  return in;
}

}  // namespace decal

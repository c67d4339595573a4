// The part of the imager the calibration observations cover: the convex hull of every
// detected corner of every view (pixels). The "observed" projection-difference figure
// fits the implied rotation and measures the difference on grid cells inside it.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "core/observations.h"
#include "core/calibrate/projection_diff.h"

namespace decal {

struct ObservedRegion {
  std::vector<cv::Point2f> hull;  // counter-clockwise polygon; empty when nothing observed
  bool contains(const cv::Point2d& q) const;
  double area_px2() const;
};

ObservedRegion observed_region(const std::vector<Observations>& sets);

// One flag per grid cell: inside the region (boundary included).
std::vector<bool> cells_inside(const ImagerGrid& grid, const ObservedRegion& region);

}  // namespace decal

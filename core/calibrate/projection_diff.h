// The projection difference between two camera models over the imager, computed the way
// mrcal.projection_diff() does (mrcal 2.2, use_uncertainties=False, distance=None i.e. at
// infinity; mrcal's doc/differencing.org):
//
//   1. grid the imager: gridn_width x gridn_height points, q0 = linspace(0, W-1, Nw) x
//      linspace(0, H-1, Nh), gridn_height = round(H/W * gridn_width) unless given
//      (Python's round: halves to even);
//   2. unproject every q0 with both models: v0 = unproject0(q0), v1 = unproject1(q0) (unit);
//   3. fit the implied rotation R10 on the cells of the fit region (mrcal's default focus
//      region: |q0 - ((W-1)/2, (H-1)/2)| < min(W,H)/6), see implied_rotation.h;
//   4. q1 = project1(R10 v0); diff = q1 - q0 on every cell.
// Cells where a model cannot unproject/project are left empty (mrcal gives nan there).
#pragma once
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/calibrate/projector.h"

namespace decal {

struct ImagerGrid {
  int nw = 0, nh = 0;
  std::vector<cv::Point2d> q;  // nh x nw, row-major
};

ImagerGrid sample_imager(int gridn_width, std::optional<int> gridn_height, cv::Size imager);

struct DiffOptions {
  int gridn_width = 60;
  std::optional<int> gridn_height;           // default: round(H/W * gridn_width)
  std::optional<cv::Point2d> focus_center;   // default ((W-1)/2, (H-1)/2)
  std::optional<double> focus_radius;        // default min(W,H)/6
  // When set (one flag per grid cell), the rotation is fitted on these cells instead of
  // the focus circle (the "observed region" figure).
  std::optional<std::vector<bool>> fit_cells;
  bool intrinsics_only = false;              // no rotation fit: R10 = identity
};

struct DiffGrid {
  ImagerGrid grid;
  std::vector<std::optional<cv::Vec2d>> diff;  // q1 - q0 per cell
  cv::Matx33d R10 = cv::Matx33d::eye();        // camera0 -> camera1
  int fit_cells = 0;                           // cells used in the rotation fit
  cv::Point2d focus_center;
  double focus_radius = 0;
  double rotation_deg() const;                 // angle of R10
};

// Both models must have the same imager size (InputError otherwise). NumericalError when
// fewer than 3 usable cells are in the fit region.
DiffGrid projection_diff(const Projector& m0, const Projector& m1, const DiffOptions& options = {});

struct DiffStats {
  double rms = 0;  // sqrt(mean |diff|^2) over the counted cells
  double max = 0;
  int cells = 0;   // cells with a difference
  int missing = 0; // selected cells where a model failed
};
// Over all cells, or only where mask[i] is true.
DiffStats diff_stats(const DiffGrid& d, const std::vector<bool>* mask = nullptr);

}  // namespace decal

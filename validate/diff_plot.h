// PNG heat map of a projection difference over the imager: |q1 - q0| per pixel
// (bilinear between grid cells) through a colour map saturating at `vmax_px`, the
// observed region outlined in white, the focus circle (when the fit used it) dashed,
// cells where a model failed in grey, a colour scale with numbers on the right, pixel
// axes, the title wrapped to fit and a legend of the outlines and the grey.
#pragma once
#include <string>

#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"

namespace decal::validate {

struct DiffPlotOptions {
  std::string title;
  double vmax_px = 1.0;       // top of the colour scale (values above it saturate)
  bool show_focus_circle = false;
  int max_width_px = 960;     // the imager is drawn scaled down to at most this width
};

// Where the heat map lies in the PNG (right of the y-axis labels, below the title).
cv::Rect diff_heatmap_area(const DiffGrid& diff, const DiffPlotOptions& options);

// Encodes the PNG and writes it atomically. Throws InputError when it cannot be written.
void write_diff_heatmap(const std::string& path, const DiffGrid& diff, const ObservedRegion& region,
                        const DiffPlotOptions& options);

// A round number >= v for the top of the scale (1, 2, 2.5, 5 x 10^k).
double nice_ceiling(double v);

}  // namespace decal::validate

#include "validate/diff_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/imaging/image_io.h"
#include "core/plots/plot_frame.h"
#include "core/io/atomic_file.h"
#include "core/error.h"

namespace decal::validate {
namespace {

constexpr int kRight = 130, kMargin = 12;
constexpr double kTitleFont = 0.55;

cv::Vec3b colour_of(double v, double vmax, const cv::Mat& lut) {
  const int i = static_cast<int>(std::lround(std::clamp(v / vmax, 0.0, 1.0) * 255.0));
  return lut.at<cv::Vec3b>(0, i);
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct Layout {
  double W = 0, H = 0;  // the imager (px)
  double scale = 1;     // canvas px per pixel
  cv::Rect heat;        // the heat map in the PNG
  cv::Size canvas;
  std::vector<std::string> title;
  std::vector<LegendEntry> legend;
};

Layout layout(const DiffGrid& d, const DiffPlotOptions& o) {
  Layout l;
  const ImagerGrid& g = d.grid;
  l.W = g.q.back().x + 1, l.H = g.q.back().y + 1;  // last cell is (W-1, H-1)
  l.scale = std::min(1.0, o.max_width_px / l.W);
  const int w = std::max(2, static_cast<int>(std::lround(l.W * l.scale)));
  const int h = std::max(2, static_cast<int>(std::lround(l.H * l.scale)));
  const int cols = kAxisLeft + w + kRight + kMargin;
  l.title = wrap_text(o.title, kTitleFont, cols - 2 * kMargin);
  const int top = title_band_height(static_cast<int>(l.title.size()));
  l.legend.push_back({LegendEntry::kLine, cv::Scalar(255, 255, 255), "observed region (hull of the corners)", 24, 2, true});
  if (o.show_focus_circle)
    l.legend.push_back({LegendEntry::kDashed, cv::Scalar(255, 255, 255), "mrcal's default fit region", 30, 2, true});
  if (std::any_of(d.diff.begin(), d.diff.end(), [](const auto& v) { return !v; }))
    l.legend.push_back({LegendEntry::kBox, cv::Scalar(150, 150, 150), "no data: a model does not project there"});
  const int legend_h = draw_legend(nullptr, {0, 0}, cols - 2 * kMargin, l.legend);
  l.heat = cv::Rect(kAxisLeft, top, w, h);
  l.canvas = cv::Size(cols, top + h + kAxisBottom + legend_h + kMargin);
  return l;
}

}  // namespace

cv::Rect diff_heatmap_area(const DiffGrid& diff, const DiffPlotOptions& options) {
  if (diff.grid.nw < 2 || diff.grid.nh < 2) throw InputError("heat map: empty grid");
  return layout(diff, options).heat;
}

double nice_ceiling(double v) {
  if (!(v > 0) || !std::isfinite(v)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10 * p;
}

void write_diff_heatmap(const std::string& path, const DiffGrid& d, const ObservedRegion& region,
                        const DiffPlotOptions& o) {
  const ImagerGrid& g = d.grid;
  if (g.nw < 2 || g.nh < 2) throw InputError("heat map: empty grid");
  const Layout l = layout(d, o);
  const double W = l.W, H = l.H, scale = l.scale;
  const int w = l.heat.width, h = l.heat.height, kTop = l.heat.y;

  cv::Mat lut_in(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) lut_in.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::applyColorMap(lut_in, lut, cv::COLORMAP_TURBO);

  cv::Mat canvas(l.canvas, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat heat = canvas(l.heat);
  const double cw = (W - 1) / (g.nw - 1), ch = (H - 1) / (g.nh - 1);
  auto len = [&](int r, int c) -> double {
    const auto& v = d.diff[static_cast<size_t>(r) * g.nw + c];
    return v ? cv::norm(*v) : NAN;
  };
  for (int y = 0; y < h; ++y) {
    const double gy = std::clamp((y + 0.5) / scale - 0.5, 0.0, H - 1) / ch;
    const int r0 = std::min(static_cast<int>(gy), g.nh - 2);
    const double fy = gy - r0;
    for (int x = 0; x < w; ++x) {
      const double gx = std::clamp((x + 0.5) / scale - 0.5, 0.0, W - 1) / cw;
      const int c0 = std::min(static_cast<int>(gx), g.nw - 2);
      const double fx = gx - c0;
      const double v = (1 - fy) * ((1 - fx) * len(r0, c0) + fx * len(r0, c0 + 1)) +
                       fy * ((1 - fx) * len(r0 + 1, c0) + fx * len(r0 + 1, c0 + 1));
      heat.at<cv::Vec3b>(y, x) = std::isfinite(v) ? colour_of(v, o.vmax_px, lut) : cv::Vec3b(150, 150, 150);
    }
  }
  auto to_canvas = [&](double qx, double qy) {  // in the heat map (outlines clip to it)
    return cv::Point(static_cast<int>(std::lround((qx + 0.5) * scale - 0.5)),
                     static_cast<int>(std::lround((qy + 0.5) * scale - 0.5)));
  };
  if (region.hull.size() >= 3) {
    std::vector<cv::Point> poly;
    for (const cv::Point2f& p : region.hull) poly.push_back(to_canvas(p.x, p.y));
    cv::polylines(heat, poly, true, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
    cv::polylines(heat, poly, true, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }
  if (o.show_focus_circle) {
    const cv::Point c = to_canvas(d.focus_center.x, d.focus_center.y);
    const int rad = static_cast<int>(std::lround(d.focus_radius * scale));
    for (int a = 0; a < 360; a += 20)
      cv::ellipse(heat, c, cv::Size(rad, rad), 0, a, a + 10, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }
  draw_pixel_axes(canvas, l.heat, -0.5, -0.5 + w / scale, -0.5, -0.5 + h / scale);
  for (size_t i = 0; i < l.title.size(); ++i)
    cv::putText(canvas, l.title[i], cv::Point(kMargin, 27 + 22 * static_cast<int>(i)), cv::FONT_HERSHEY_SIMPLEX,
                kTitleFont, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  draw_legend(&canvas, cv::Point(kMargin, kTop + h + kAxisBottom + 4), canvas.cols - 2 * kMargin, l.legend);

  // Colour scale: 0 at the bottom, vmax (saturating) at the top.
  const int bx = l.heat.x + w + 20, bw = 24;
  for (int y = 0; y < h; ++y) {
    const double v = o.vmax_px * (1.0 - static_cast<double>(y) / (h - 1));
    cv::line(canvas, cv::Point(bx, kTop + y), cv::Point(bx + bw, kTop + y), cv::Scalar(colour_of(v, o.vmax_px, lut)));
  }
  cv::rectangle(canvas, cv::Rect(bx, kTop, bw + 1, h), cv::Scalar(0, 0, 0), 1);
  for (int t = 0; t <= 4; ++t) {
    const double v = o.vmax_px * t / 4.0;
    const int y = kTop + static_cast<int>(std::lround((h - 1) * (1.0 - t / 4.0)));
    cv::line(canvas, cv::Point(bx + bw, y), cv::Point(bx + bw + 5, y), cv::Scalar(0, 0, 0), 1);
    cv::putText(canvas, label(v) + (t == 4 ? "+ px" : ""), cv::Point(bx + bw + 8, y + 5), cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }

  const std::vector<unsigned char> png = encode_png(canvas, path);  // core/imaging/image_io.h
  write_file_atomic(path, std::string(png.begin(), png.end()));
}

}  // namespace decal::validate

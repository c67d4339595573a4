#include "validate/diff_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/imaging/image_io.h"
#include "core/io/atomic_file.h"
#include "core/error.h"

namespace decal::validate {
namespace {

constexpr int kTop = 44, kRight = 130, kMargin = 12;

cv::Vec3b colour_of(double v, double vmax, const cv::Mat& lut) {
  const int i = static_cast<int>(std::lround(std::clamp(v / vmax, 0.0, 1.0) * 255.0));
  return lut.at<cv::Vec3b>(0, i);
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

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
  const double W = g.q.back().x + 1, H = g.q.back().y + 1;  // last cell is (W-1, H-1)
  const double scale = std::min(1.0, o.max_width_px / W);
  const int w = std::max(2, static_cast<int>(std::lround(W * scale)));
  const int h = std::max(2, static_cast<int>(std::lround(H * scale)));

  cv::Mat lut_in(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) lut_in.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::applyColorMap(lut_in, lut, cv::COLORMAP_TURBO);

  cv::Mat canvas(h + kTop + kMargin, w + kRight + kMargin, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat heat = canvas(cv::Rect(kMargin, kTop, w, h));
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
  auto to_canvas = [&](double qx, double qy) {
    return cv::Point(static_cast<int>(std::lround((qx + 0.5) * scale - 0.5)) + kMargin,
                     static_cast<int>(std::lround((qy + 0.5) * scale - 0.5)) + kTop);
  };
  if (region.hull.size() >= 3) {
    std::vector<cv::Point> poly;
    for (const cv::Point2f& p : region.hull) poly.push_back(to_canvas(p.x, p.y));
    cv::polylines(canvas, poly, true, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
    cv::polylines(canvas, poly, true, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }
  if (o.show_focus_circle) {
    const cv::Point c = to_canvas(d.focus_center.x, d.focus_center.y);
    const int rad = static_cast<int>(std::lround(d.focus_radius * scale));
    for (int a = 0; a < 360; a += 20)
      cv::ellipse(canvas, c, cv::Size(rad, rad), 0, a, a + 10, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }
  cv::rectangle(canvas, cv::Rect(kMargin - 1, kTop - 1, w + 2, h + 2), cv::Scalar(0, 0, 0), 1);
  // Title shrunk to fit the canvas width.
  double font = 0.55;
  int baseline = 0;
  while (font > 0.3 &&
         cv::getTextSize(o.title, cv::FONT_HERSHEY_SIMPLEX, font, 1, &baseline).width > canvas.cols - 2 * kMargin)
    font -= 0.05;
  cv::putText(canvas, o.title, cv::Point(kMargin, 28), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);

  // Colour scale: 0 at the bottom, vmax (saturating) at the top.
  const int bx = kMargin + w + 20, bw = 24;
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

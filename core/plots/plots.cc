#include "core/plots/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/imaging/image_io.h"
#include "core/plots/plot_frame.h"
#include "core/calibrate/outliers.h"

namespace decal {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(160, 160, 160), kWhite(255, 255, 255);
const cv::Scalar kBlue(200, 60, 0), kRed(0, 0, 220), kGreen(0, 160, 0), kMagenta(200, 0, 200);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kTitleBand = 40;   // px above the plot area for the title
constexpr int kShift = 4;        // sub-pixel bits for cv drawing

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// Maps a region of pixel coordinates onto a canvas kPlotWidth wide, below a title band.
struct Canvas {
  cv::Mat img;         // the whole PNG: title band + plot area (+ axes and legend)
  cv::Mat area;        // the plot area (a view into img); drawing clips to it
  cv::Rect area_rect;  // where the plot area lies in img
  cv::Point2d origin;  // pixel coordinates of the plot area's top-left corner
  double scale = 1;    // canvas px per pixel

  // The plot area spans the whole width below a one-line title (ellipsized to fit).
  Canvas(const cv::Rect2d& region, const std::string& title) {
    scale = kPlotWidth / region.width;
    origin = region.tl();
    const int h = static_cast<int>(std::ceil(region.height * scale));
    img = cv::Mat(h + kTitleBand, kPlotWidth, CV_8UC3, kWhite);
    area_rect = cv::Rect(0, kTitleBand, kPlotWidth, h);
    area = img(area_rect);
    cv::putText(img, ellipsize(title, 0.6, kPlotWidth - 20), cv::Point(10, 27), kFont, 0.6, kBlack, 1, cv::LINE_AA);
  }
  // With pixel axes: the title wrapped over as many lines as it needs (up to 3), the plot
  // area right of the y tick labels and `right` px short of the right edge, the x ticks
  // below it and then `legend_height` px for a legend (draw_legend at legend_origin()).
  Canvas(const cv::Rect2d& region, const std::string& title, int right, int legend_height) {
    const int w = area_width(right);
    scale = w / region.width;
    origin = region.tl();
    const std::vector<std::string> lines = wrap_text(title, kTitleFontScale, kPlotWidth - 20);
    const int top = title_band_height(static_cast<int>(lines.size()));
    const int h = static_cast<int>(std::ceil(region.height * scale));
    img = cv::Mat(top + h + kAxisBottom + legend_height + 10, kPlotWidth, CV_8UC3, kWhite);
    area_rect = cv::Rect(kAxisLeft, top, w, h);
    area = img(area_rect);
    draw_title(img, lines);
    draw_pixel_axes(img, area_rect, origin.x, origin.x + w / scale, origin.y, origin.y + h / scale);
  }
  static int area_width(int right) { return kPlotWidth - kAxisLeft - right; }
  cv::Point legend_origin() const { return {10, area_rect.y + area_rect.height + kAxisBottom + 4}; }
  int legend_width() const { return kPlotWidth - 20; }
  // Pixel (0,0)-centre convention: pixel p covers [p-0.5, p+0.5]; region.tl() is an edge.
  cv::Point2d map(const cv::Point2d& q) const {
    return {(q.x - origin.x) * scale, (q.y - origin.y) * scale};
  }
  cv::Point fixed(const cv::Point2d& c) const {  // for cv:: drawing with kShift
    return {static_cast<int>(std::lround(c.x * (1 << kShift))), static_cast<int>(std::lround(c.y * (1 << kShift)))};
  }
  void line(const cv::Point2d& a, const cv::Point2d& b, const cv::Scalar& col, int w = 1) {
    cv::line(area, fixed(a), fixed(b), col, w, cv::LINE_AA, kShift);
  }
  void dot(const cv::Point2d& a, double r, const cv::Scalar& col) {
    cv::circle(area, fixed(a), static_cast<int>(std::lround(r * (1 << kShift))), col, cv::FILLED, cv::LINE_AA, kShift);
  }
  void outline(const cv::Size& image) {
    cv::rectangle(area, fixed(map({-0.5, -0.5})), fixed(map({image.width - 0.5, image.height - 0.5})), kBlack, 1,
                  cv::LINE_AA, kShift);
  }
};

void write_png(const std::string& path, const cv::Mat& img) {
  const std::vector<unsigned char> buf = encode_png(img, path);
  write_file_atomic(path, std::string(buf.begin(), buf.end()));
}

cv::Scalar view_colour(size_t v, size_t n) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<double>(170 * v / std::max<size_t>(n, 1)), 230, 200)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

// The largest of 1, 2, 5 x 10^k not above x.
double round_down_125(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= x) return m * p;
  return p;
}

// The legend of the view colours: one swatch + image name per view in columns, or, when
// that would take more than kMaxViewRows rows, the colour strip in file order with the
// first and last names. Draws when `img` is not null; returns the height used.
constexpr int kMaxViewRows = 6;
int view_legend(cv::Mat* img, cv::Point origin, int max_width, const Observations& obs) {
  const size_t n = obs.views.size();
  if (n == 0) return 0;
  const std::string head = "views (" + std::to_string(n) + "):";
  const int head_w = text_width(head, kLabelFontScale) + 12;
  int name_w = 0;
  for (const View& v : obs.views) name_w = std::max(name_w, text_width(v.name, kLabelFontScale));
  const int cell = std::clamp(name_w + 18 + 7 + 14, 90, 230);
  const int cols = std::max(1, (max_width - head_w) / cell);
  if ((n + cols - 1) / cols <= static_cast<size_t>(kMaxViewRows)) {
    if (img) cv::putText(*img, head, origin + cv::Point(0, 16), kFont, kLabelFontScale, kBlack, 1, cv::LINE_AA);
    std::vector<LegendEntry> entries;
    for (size_t v = 0; v < n; ++v)
      entries.push_back({LegendEntry::kBox, view_colour(v, n), obs.views[v].name.empty() ? std::to_string(v + 1)
                                                                                          : obs.views[v].name});
    return draw_legend(img, origin + cv::Point(head_w, 0), cols * cell, entries, cell);
  }
  // compact: a strip of n segments, numbered, the ends named
  const int strip_w = std::min(480, max_width - head_w);
  if (img) {
    cv::putText(*img, head, origin + cv::Point(0, 16), kFont, kLabelFontScale, kBlack, 1, cv::LINE_AA);
    for (size_t v = 0; v < n; ++v) {
      const int x0 = origin.x + head_w + static_cast<int>(strip_w * v / n);
      const int x1 = origin.x + head_w + static_cast<int>(strip_w * (v + 1) / n);
      cv::rectangle(*img, cv::Rect(x0, origin.y + 4, std::max(1, x1 - x0), 14), view_colour(v, n), cv::FILLED);
    }
    cv::rectangle(*img, cv::Rect(origin.x + head_w, origin.y + 4, strip_w, 14), kBlack, 1);
    const int text_x = origin.x + head_w + strip_w + 12;
    // "in file order: 1 = first name, n = last name", each name shortened to half the room
    const std::string a = "in file order: 1 = ", b = ", " + std::to_string(n) + " = ";
    const int room = (origin.x + max_width - text_x - text_width(a + b, kLabelFontScale)) / 2;
    const std::string ends = a + ellipsize(obs.views.front().name, kLabelFontScale, room) + b +
                             ellipsize(obs.views.back().name, kLabelFontScale, room);
    cv::putText(*img, ends, cv::Point(text_x, origin.y + 16), kFont, kLabelFontScale, kBlack, 1, cv::LINE_AA);
    for (size_t k = 0; k <= 4; ++k) {
      const size_t v = k * (n - 1) / 4;
      const int x = origin.x + head_w + static_cast<int>(strip_w * (v + 0.5) / n);
      const std::string s = std::to_string(v + 1);
      cv::putText(*img, s, cv::Point(x - text_width(s, kTickFontScale) / 2, origin.y + 36), kFont, kTickFontScale,
                  kBlack, 1, cv::LINE_AA);
    }
  }
  return 2 * kLegendRow;
}

cv::Mat plot_residuals(const Observations& obs, const Residuals& res,
                       double threshold_px, cv::Size image) {
  std::vector<double> norms;
  double sum2 = 0;
  int outliers = 0;
  for (size_t v = 0; v < res.size(); ++v)
    for (size_t i = 0; i < res[v].size(); ++i)
      if (res[v][i]) {
        const double n = cv::norm(*res[v][i]);
        if (n > threshold_px) {
          ++outliers;
          continue;
        }
        norms.push_back(n);
        sum2 += n * n;
      }
  std::sort(norms.begin(), norms.end());
  const double p95 = norms.empty() ? 1.0 : std::max(norms[norms.size() * 95 / 100], 1e-12);
  // magnification: the 95th percentile residual is drawn 3% of the canvas width long
  const double canvas_per_px_residual = 0.03 * kPlotWidth / p95;
  const int right = 16;
  const double magnification = canvas_per_px_residual / (Canvas::area_width(right) / double(image.width));
  const double cap = 0.1 * kPlotWidth;  // outliers are drawn at most this long, in their direction
  // legend: what a vector is, its scale bar (a round number of residual pixels), outliers, views
  const double bar_px = round_down_125(0.1 * kPlotWidth / canvas_per_px_residual);
  std::vector<LegendEntry> key = {
      {LegendEntry::kDot, kBlack, "corner as detected"},
      {LegendEntry::kLine, kBlack, "residual detected - model from the corner, x" + fmt("%.3g", magnification)},
      {LegendEntry::kLine, kBlack, fmt("%g px of residual", bar_px), bar_px * canvas_per_px_residual, 2},
      {LegendEntry::kLine, kMagenta,
       threshold_px < 1e299 ? "outlier (> " + fmt("%.3g", threshold_px) + " px), drawn at most " + fmt("%.0f", cap) +
                                  " px long"
                            : "outlier",
       24, 2}};
  const int key_h = draw_legend(nullptr, {0, 0}, kPlotWidth - 20, key);
  const int views_h = view_legend(nullptr, {0, 0}, kPlotWidth - 20, obs);
  Canvas c(cv::Rect2d(-0.5, -0.5, image.width, image.height),
           "reprojection residuals (x" + fmt("%.3g", magnification) + "), RMS " +
               fmt("%.3f", std::sqrt(sum2 / std::max<size_t>(norms.size(), 1))) + " px over " +
               std::to_string(norms.size()) + " corners, " + std::to_string(outliers) + " outliers (magenta)",
           right, key_h + views_h);
  c.outline(image);
  for (size_t v = 0; v < res.size(); ++v) {
    const cv::Scalar col = view_colour(v, res.size());
    for (size_t i = 0; i < res[v].size(); ++i) {
      if (!res[v][i]) continue;
      const cv::Point2d a = c.map(obs.views[v].points[i]);
      const cv::Point2d e = *res[v][i];
      const bool out = cv::norm(e) > threshold_px;
      const double len = cv::norm(e) * canvas_per_px_residual;
      const cv::Point2d d = len > cap ? e * (cap / len * canvas_per_px_residual) : e * canvas_per_px_residual;
      c.line(a, a + d, out ? kMagenta : col, out ? 2 : 1);
      c.dot(a, 1.2, out ? kMagenta : col);
    }
  }
  const cv::Point lo = c.legend_origin();
  draw_legend(&c.img, lo, c.legend_width(), key);
  view_legend(&c.img, lo + cv::Point(0, key_h), c.legend_width(), obs);
  return c.img;
}

// A colour bar right of the plot area `area` of `img` (the canvas leaves room for it), 0 at the
// bottom and `vmax` at the top, ticks at round values, `label` above it.
template <class ColourOf>
void draw_colour_bar(cv::Mat& img, const cv::Rect& area, double vmax, const ColourOf& colour_of, const std::string& label) {
  const int bx = area.x + area.width + 24, bw = 24;
  const int by0 = area.y + 20, by1 = area.y + area.height - 1;
  for (int y = by0; y <= by1; ++y)
    cv::line(img, cv::Point(bx, y), cv::Point(bx + bw, y), colour_of(vmax * (by1 - y) / double(by1 - by0)));
  cv::rectangle(img, cv::Rect(bx, by0, bw + 1, by1 - by0 + 1), kBlack, 1);
  cv::putText(img, label, cv::Point(bx - 8, by0 - 8), kFont, kTickFontScale, kBlack, 1, cv::LINE_AA);
  const double step = tick_step(vmax, 5);
  for (double t = 0; t <= vmax * (1 + 1e-9); t += step) {
    const int y = by1 - static_cast<int>(std::lround((by1 - by0) * t / vmax));
    cv::line(img, cv::Point(bx + bw, y), cv::Point(bx + bw + 5, y), kBlack, 1);
    cv::putText(img, fmt("%g", t), cv::Point(bx + bw + 8, y + 5), kFont, kTickFontScale, kBlack, 1, cv::LINE_AA);
  }
}

cv::Mat plot_magnitude(const Observations& obs, const Residuals& res, double threshold_px, cv::Size image) {
  // cells of about 1/24 of the width, square
  const int nx = 24;
  const double cell = image.width / static_cast<double>(nx);
  const int ny = std::max(1, static_cast<int>(std::ceil(image.height / cell)));
  std::vector<double> sum2(nx * ny, 0.0);
  std::vector<int> n(nx * ny, 0);
  for (size_t v = 0; v < res.size(); ++v)
    for (size_t i = 0; i < res[v].size(); ++i) {
      if (!res[v][i] || cv::norm(*res[v][i]) > threshold_px) continue;
      const cv::Point2d q = obs.views[v].points[i];
      const int cx = std::clamp(static_cast<int>((q.x + 0.5) / cell), 0, nx - 1);
      const int cy = std::clamp(static_cast<int>((q.y + 0.5) / cell), 0, ny - 1);
      sum2[cy * nx + cx] += res[v][i]->dot(*res[v][i]);
      ++n[cy * nx + cx];
    }
  double vmax = 0;
  for (int k = 0; k < nx * ny; ++k)
    if (n[k]) vmax = std::max(vmax, std::sqrt(sum2[k] / n[k]));
  if (vmax <= 0) vmax = 1;
  const cv::Scalar kNoData(210, 210, 210);
  const std::vector<LegendEntry> key = {
      {LegendEntry::kBox, kNoData, "no data: no inlier corner in the cell"},
      {LegendEntry::kText, kBlack, "cells of " + fmt("%.1f", cell) + " x " + fmt("%.1f", cell) +
                                       " px; colour: RMS of the inliers' |residual| in the cell"}};
  const int right = 130;  // the colour bar and its labels
  Canvas c(cv::Rect2d(-0.5, -0.5, image.width, image.height),
           "RMS reprojection residual per cell (" + std::to_string(nx) + "x" + std::to_string(ny) + " cells), max " +
               fmt("%.3f", vmax) + " px",
           right, draw_legend(nullptr, {0, 0}, kPlotWidth - 20, key));
  cv::Mat lut(1, 256, CV_8UC1);
  for (int k = 0; k < 256; ++k) lut.at<uchar>(k) = static_cast<uchar>(k);
  cv::Mat colours;
  cv::applyColorMap(lut, colours, cv::COLORMAP_VIRIDIS);
  auto colour_of = [&](double value) {
    const int k = std::clamp(static_cast<int>(std::lround(255 * value / vmax)), 0, 255);
    const auto b = colours.at<cv::Vec3b>(0, k);
    return cv::Scalar(b[0], b[1], b[2]);
  };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int k = y * nx + x;
      const cv::Point2d a = c.map({x * cell - 0.5, y * cell - 0.5}), b = c.map({(x + 1) * cell - 0.5, (y + 1) * cell - 0.5});
      const cv::Point p0(static_cast<int>(std::lround(a.x)), static_cast<int>(std::lround(a.y)));
      const cv::Point p1(static_cast<int>(std::lround(b.x)) - 1, static_cast<int>(std::lround(b.y)) - 1);
      cv::rectangle(c.area, p0, p1, n[k] ? colour_of(std::sqrt(sum2[k] / n[k])) : kNoData, cv::FILLED);
    }
  draw_colour_bar(c.img, c.area_rect, vmax, colour_of, "RMS [px]");
  draw_legend(&c.img, c.legend_origin(), c.legend_width(), key);
  return c.img;
}

// The view whose present corners span the largest convex hull (the most of the field).
size_t widest_view(const Observations& obs) {
  size_t best = 0;
  double best_area = -1;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    std::vector<cv::Point2f> pts;
    for (size_t i = 0; i < obs.views[v].points.size(); ++i)
      if (obs.views[v].present(static_cast<int>(i))) pts.emplace_back(obs.views[v].points[i]);
    if (pts.size() < 3) continue;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    const double a = cv::contourArea(hull);
    if (a > best_area) {
      best_area = a;
      best = v;
    }
  }
  return best;
}

cv::Mat plot_distortion(const Calibration& cal, const Observations& obs, cv::Size image) {
  // The field on a 24 x 18 grid over the imager (grey), and one view's corners as in
  // Ricolfe-Viala 2013 Fig. 3: detected blue, corrected red.
  const cv::Point2d centre = image_centre(image);
  const cv::Rect2d limit(centre.x - image.width, centre.y - image.height, 2.0 * image.width, 2.0 * image.height);
  cv::Rect2d region(-0.5, -0.5, image.width, image.height);
  int off_canvas = 0;
  auto corrected = [&](const cv::Point2d& qd) -> std::optional<cv::Point2d> {
    const auto x = cal.unproject(qd);
    if (!x) return std::nullopt;
    const cv::Point2d qo = apply_K(cal.camera.K, *x);
    if (!limit.contains(qo)) {
      ++off_canvas;
      return std::nullopt;
    }
    // (cv::Rect's |= ignores empty rectangles: grow the box by hand)
    const double x0 = std::min(region.x, qo.x), y0 = std::min(region.y, qo.y);
    const double x1 = std::max(region.x + region.width, qo.x), y1 = std::max(region.y + region.height, qo.y);
    region = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
    return qo;
  };
  std::vector<std::pair<cv::Point2d, cv::Point2d>> grid, view_pairs;
  constexpr int kGx = 24, kGy = 18;
  for (int gy = 0; gy < kGy; ++gy)
    for (int gx = 0; gx < kGx; ++gx) {
      const cv::Point2d qd((gx + 0.5) * image.width / kGx - 0.5, (gy + 0.5) * image.height / kGy - 0.5);
      if (auto qo = corrected(qd)) grid.emplace_back(qd, *qo);
    }
  const size_t v = widest_view(obs);
  const std::string view_name = obs.views.empty() ? "" : obs.views[v].name;
  if (!obs.views.empty())
    for (size_t i = 0; i < obs.views[v].points.size(); ++i)
      if (obs.views[v].present(static_cast<int>(i)))
        if (auto qo = corrected(obs.views[v].points[i])) view_pairs.emplace_back(obs.views[v].points[i], *qo);
  const double margin = 0.03 * std::max(region.width, region.height);
  region = cv::Rect2d(region.x - margin, region.y - margin, region.width + 2 * margin, region.height + 2 * margin);
  const bool paper = cal.correction && cal.correction->kind == "paper" && cal.correction->cai_radius_px > 0;
  const int right = 16;
  const double scale = Canvas::area_width(right) / region.width;  // as the Canvas will compute it
  const double ref_px = distortion_reference_px(scale);
  const std::string shown = ellipsize(view_name, kLabelFontScale, 360);
  std::vector<LegendEntry> key = {
      {LegendEntry::kArrow, kGrey,
       "arrow of " + fmt("%.0f", ref_px * scale) + " px = " + fmt("%g", ref_px) + " px of distortion (to the axes' scale)",
       ref_px * scale},
      {LegendEntry::kText, kBlack,
       "grey: from a pixel of a " + std::to_string(kGx) + " x " + std::to_string(kGy) +
           " grid to where a pin-hole camera (same K) sees its ray"},
      {LegendEntry::kDot, kBlue, "corner of " + shown + " as detected"},
      {LegendEntry::kDot, kRed, "the same corner corrected (pin-hole)"},
      {LegendEntry::kLine, kBlack, "detected -> corrected"},
      {LegendEntry::kOutline, kBlack, "the image, " + std::to_string(image.width) + " x " + std::to_string(image.height)}};
  if (paper)
    key.push_back({LegendEntry::kLine, kGreen, "CAI circle, r = " + fmt("%.0f", cal.correction->cai_radius_px) + " px",
                   24, 2});
  if (off_canvas)
    key.push_back({LegendEntry::kText, kBlack,
                   std::to_string(off_canvas) + " points left out (corrected farther than one image size)"});
  Canvas c(region,
           "distortion (" + std::string(cal.camera.distortion ? cal.camera.distortion->name() : "none") +
               "): the field over the image and the corners of " + view_name,
           right, draw_legend(nullptr, {0, 0}, kPlotWidth - 20, key));
  c.outline(image);
  for (const auto& [qd, qo] : grid) {
    c.line(c.map(qd), c.map(qo), kGrey, 1);
    c.dot(c.map(qo), 1.5, kGrey);
  }
  for (const auto& [qd, qo] : view_pairs) c.line(c.map(qd), c.map(qo), kBlack, 1);
  for (const auto& [qd, qo] : view_pairs) c.dot(c.map(qd), 2.5, kBlue);
  for (const auto& [qd, qo] : view_pairs) c.dot(c.map(qo), 2.5, kRed);
  if (paper) {
    const cv::Point2d m = c.map(centre);
    cv::circle(c.area, c.fixed(m), static_cast<int>(std::lround(cal.correction->cai_radius_px * c.scale * (1 << kShift))),
               kGreen, 2, cv::LINE_AA, kShift);
  }
  draw_legend(&c.img, c.legend_origin(), c.legend_width(), key);
  return c.img;
}

// The projection 1-sigma (core/calibrate/uncertainty.h) over the imager, interpolated from its
// grid; the colour scale saturates at twice the maximum over the observed region. Black dots: the
// used corners; white line: the valid-intrinsics region; grey: no projection (a grid point
// around the canvas pixel has none).
cv::Mat plot_uncertainty(const Calibration& cal, const Observations& obs, cv::Size image) {
  const Calibration::UncertaintyMap& m = *cal.uncertainty_map;
  const cv::Vec3d& u = *cal.projection_uncertainty_px;
  const double vmax = u[2] > 0 ? 2 * u[2] : 1.0;
  int no_projection = 0;
  for (double s : m.sigma_px) no_projection += !std::isfinite(s);
  const cv::Scalar kNoProjection(210, 210, 210);
  const std::vector<LegendEntry> key = {
      {LegendEntry::kBox, kNoProjection,
       "no projection: the lens has no ray there (" + std::to_string(no_projection) + " of " +
           std::to_string(m.sigma_px.size()) + " grid points)"},
      {LegendEntry::kDot, kBlack, "used corner"},
      {LegendEntry::kLine, kWhite, "valid-intrinsics region: 1-sigma below the noise " + fmt("%.3g", m.noise_px) + " px",
       24, 2, true},
      {LegendEntry::kText, kBlack,
       "colour: worst-direction 1-sigma of a ray's projection, from a " + std::to_string(m.nx) + " x " +
           std::to_string(m.ny) + " grid"}};
  const int right = 130;  // the colour bar and its labels
  Canvas c(cv::Rect2d(-0.5, -0.5, image.width, image.height),
           "projection 1-sigma of rays (px), centre " + fmt("%.3f", u[0]) + ", median " + fmt("%.3f", u[1]) +
               ", max " + fmt("%.3f", u[2]) + " over the corners' hull",
           right, draw_legend(nullptr, {0, 0}, kPlotWidth - 20, key));
  cv::Mat lut(1, 256, CV_8UC1), colours;
  for (int k = 0; k < 256; ++k) lut.at<uchar>(k) = static_cast<uchar>(k);
  cv::applyColorMap(lut, colours, cv::COLORMAP_VIRIDIS);
  auto colour_of = [&](double value) {
    const int k = std::clamp(static_cast<int>(std::lround(255 * value / vmax)), 0, 255);
    const auto b = colours.at<cv::Vec3b>(0, k);
    return cv::Scalar(b[0], b[1], b[2]);
  };
  for (int y = 0; y < c.area.rows; ++y)
    for (int x = 0; x < c.area.cols; ++x) {
      // the image pixel under this canvas pixel, in grid coordinates, bilinear between the four
      // grid points around it
      const cv::Point2d q = c.origin + cv::Point2d((x + 0.5) / c.scale, (y + 0.5) / c.scale);
      const double gx = std::clamp(q.x * (m.nx - 1) / std::max(1, image.width - 1), 0.0, m.nx - 1.0);
      const double gy = std::clamp(q.y * (m.ny - 1) / std::max(1, image.height - 1), 0.0, m.ny - 1.0);
      const int i = std::min(static_cast<int>(gx), m.nx - 2), j = std::min(static_cast<int>(gy), m.ny - 2);
      const double fx = gx - i, fy = gy - j;
      const auto at = [&](int a, int b) { return m.sigma_px[b * m.nx + a]; };
      const double v = (1 - fy) * ((1 - fx) * at(i, j) + fx * at(i + 1, j)) + fy * ((1 - fx) * at(i, j + 1) + fx * at(i + 1, j + 1));
      const cv::Scalar col = std::isfinite(v) ? colour_of(v) : kNoProjection;
      c.area.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(col[0]), uchar(col[1]), uchar(col[2]));
    }
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (size_t i = 0; i < obs.views[v].points.size(); ++i)
      if ((v < cal.used_weights.size() ? cal.used_weights[v][i] : obs.views[v].weights[i]) > 0)
        c.dot(c.map(obs.views[v].points[i]), 1.2, kBlack);
  for (size_t k = 1; k < m.valid_region.size(); ++k)
    c.line(c.map(m.valid_region[k - 1]), c.map(m.valid_region[k]), kWhite, 2);
  c.outline(image);
  draw_colour_bar(c.img, c.area_rect, vmax, colour_of, "1-sigma [px]");
  draw_legend(&c.img, c.legend_origin(), c.legend_width(), key);
  return c.img;
}

}  // namespace

double distortion_reference_px(double canvas_per_px) { return round_down_125(150.0 / canvas_per_px); }

std::vector<std::string> write_plots(const std::string& dir, const Calibration& cal, const Board& board,
                                     const Observations& obs) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw InputError(dir, 0, "cannot create the plot directory");
  const cv::Size image(cal.camera.image_width, cal.camera.image_height);
  if (image.width <= 0 || image.height <= 0) throw InputError("plots: the calibration has no image size");
  const Residuals res = reprojection_residuals(cal, board, obs);
  const auto t = robust_threshold(res, obs);
  const double threshold = t ? t->threshold_px : 1e300;
  const std::string base = (std::filesystem::path(dir) / "").string();
  std::vector<std::pair<std::string, cv::Mat>> plots = {
      {base + "residuals.png", plot_residuals(obs, res, threshold, image)},
      {base + "residual_magnitude.png", plot_magnitude(obs, res, threshold, image)},
      {base + "distortion.png", plot_distortion(cal, obs, image)},
  };
  if (cal.uncertainty_map && cal.projection_uncertainty_px)
    plots.emplace_back(base + "uncertainty.png", plot_uncertainty(cal, obs, image));
  std::vector<std::string> paths;
  for (const auto& [path, img] : plots) {
    write_png(path, img);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace decal

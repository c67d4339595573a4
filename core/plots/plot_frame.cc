#include "core/plots/plot_frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace decal {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(0, 0, 0);

void put(cv::Mat& img, const std::string& s, cv::Point at, double scale) {
  cv::putText(img, s, at, kFont, scale, kInk, 1, cv::LINE_AA);
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-9 ? 0.0 : v);
  return buf;
}

}  // namespace

int text_width(const std::string& text, double font_scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, font_scale, 1, &baseline).width;
}

std::string ellipsize(const std::string& text, double font_scale, int max_width) {
  if (text_width(text, font_scale) <= max_width) return text;
  for (size_t keep = text.size(); keep-- > 0;) {
    const size_t head = keep / 2, tail = keep - head;
    const std::string s = text.substr(0, head) + "..." + text.substr(text.size() - tail);
    if (text_width(s, font_scale) <= max_width) return s;
  }
  return "";
}

std::vector<std::string> wrap_text(const std::string& text, double font_scale, int max_width, int max_lines) {
  std::vector<std::string> words;
  for (size_t i = 0; i < text.size();) {
    const size_t j = std::min(text.find(' ', i), text.size());
    if (j > i) words.push_back(text.substr(i, j - i));
    i = j + 1;
  }
  std::vector<std::string> lines;
  std::string line;
  for (const std::string& w : words) {
    const std::string joined = line.empty() ? w : line + " " + w;
    if (line.empty() || text_width(joined, font_scale) <= max_width || static_cast<int>(lines.size()) + 1 >= max_lines) {
      line = joined;
    } else {
      lines.push_back(line);
      line = w;
    }
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  for (std::string& l : lines) l = ellipsize(l, font_scale, max_width);
  return lines;
}

int title_band_height(int lines) { return 14 + 22 * std::max(lines, 1) + 22; }

void draw_title(cv::Mat& img, const std::vector<std::string>& lines, int x) {
  for (size_t i = 0; i < lines.size(); ++i)
    put(img, lines[i], cv::Point(x, 27 + 22 * static_cast<int>(i)), kTitleFontScale);
}

double tick_step(double span, int target) {
  const double raw = std::abs(span) / std::max(target, 1);
  if (!(raw > 0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

void draw_pixel_axes(cv::Mat& img, const cv::Rect& area, double x0, double x1, double y0, double y1) {
  cv::rectangle(img, cv::Rect(area.x - 1, area.y - 1, area.width + 2, area.height + 2), kInk, 1);
  const int bottom = area.y + area.height;
  // x: ticks below the area, labels centred under them (skipped where they would overlap)
  const double sx = tick_step(x1 - x0, std::max(2, area.width / 100));
  int last_right = -1000;
  for (double t = std::ceil(std::min(x0, x1) / sx) * sx; t <= std::max(x0, x1) + 1e-9; t += sx) {
    const int cx = area.x + static_cast<int>(std::lround((t - x0) / (x1 - x0) * area.width));
    cv::line(img, cv::Point(cx, bottom), cv::Point(cx, bottom + 5), kInk, 1);
    const std::string s = tick_label(t);
    const int w = text_width(s, kTickFontScale);
    if (cx - w / 2 < last_right + 6 || cx + w / 2 >= img.cols) continue;
    put(img, s, cv::Point(cx - w / 2, bottom + 20), kTickFontScale);
    last_right = cx + w / 2;
  }
  const std::string xcap = "x [px]";
  put(img, xcap, cv::Point(area.x + (area.width - text_width(xcap, kTickFontScale)) / 2, bottom + 37), kTickFontScale);
  // y: ticks left of the area, labels right-aligned against them
  const double sy = tick_step(y1 - y0, std::max(2, area.height / 100));
  for (double t = std::ceil(std::min(y0, y1) / sy) * sy; t <= std::max(y0, y1) + 1e-9; t += sy) {
    const int cy = area.y + static_cast<int>(std::lround((t - y0) / (y1 - y0) * area.height));
    cv::line(img, cv::Point(area.x - 6, cy), cv::Point(area.x - 1, cy), kInk, 1);
    const std::string s = tick_label(t);
    put(img, s, cv::Point(std::max(0, area.x - 9 - text_width(s, kTickFontScale)), cy + 5), kTickFontScale);
  }
  put(img, "y [px]", cv::Point(std::max(0, area.x - kAxisLeft + 4), area.y - 8), kTickFontScale);
}

int draw_legend(cv::Mat* img, cv::Point origin, int max_width, const std::vector<LegendEntry>& entries,
                int cell_width) {
  if (entries.empty()) return 0;
  int x = origin.x, y = origin.y;
  for (const LegendEntry& e : entries) {
    const int sw = e.kind == LegendEntry::kText ? 0
                   : (e.kind == LegendEntry::kBox || e.kind == LegendEntry::kOutline) ? 18
                   : e.kind == LegendEntry::kDot ? 8
                                                 : static_cast<int>(std::lround(e.length));
    const int gap = sw ? 7 : 0;
    const std::string label =
        ellipsize(e.label, kLabelFontScale, (cell_width > 0 ? std::min(cell_width, max_width) : max_width) - sw - gap - 8);
    const int ew = cell_width > 0 ? std::min(cell_width, max_width)
                                  : std::min(max_width, sw + gap + text_width(label, kLabelFontScale) + 22);
    if (x > origin.x && x + ew > origin.x + max_width) {
      x = origin.x;
      y += kLegendRow;
    }
    if (img) {
      const int cy = y + 11;
      if (e.on_dark) cv::rectangle(*img, cv::Rect(x - 3, cy - 9, sw + 6, 19), cv::Scalar(70, 70, 70), cv::FILLED);
      switch (e.kind) {
        case LegendEntry::kBox:
          cv::rectangle(*img, cv::Rect(x, cy - 6, sw, 13), e.colour, cv::FILLED);
          cv::rectangle(*img, cv::Rect(x, cy - 6, sw, 13), kInk, 1);
          break;
        case LegendEntry::kOutline:
          cv::rectangle(*img, cv::Rect(x, cy - 6, sw, 13), e.colour, e.thickness);
          break;
        case LegendEntry::kLine:
          cv::line(*img, cv::Point(x, cy), cv::Point(x + sw, cy), e.colour, e.thickness, cv::LINE_AA);
          break;
        case LegendEntry::kArrow:  // as the plots draw them: a line ending in a dot
          cv::line(*img, cv::Point(x, cy), cv::Point(x + sw, cy), e.colour, e.thickness, cv::LINE_AA);
          cv::circle(*img, cv::Point(x + sw, cy), 2, e.colour, cv::FILLED, cv::LINE_AA);
          break;
        case LegendEntry::kDot:
          cv::circle(*img, cv::Point(x + 4, cy), 3, e.colour, cv::FILLED, cv::LINE_AA);
          break;
        case LegendEntry::kDashed:
          for (int d = 0; d < sw; d += 10)
            cv::line(*img, cv::Point(x + d, cy), cv::Point(x + std::min(d + 6, sw), cy), e.colour, e.thickness,
                     cv::LINE_AA);
          break;
        case LegendEntry::kText:
          break;
      }
      put(*img, label, cv::Point(x + sw + gap, y + 16), kLabelFontScale);
    }
    x += ew;
  }
  return y + kLegendRow - origin.y;
}

}  // namespace decal

// Text, pixel axes and legends shared by decal's PNG plots (core/plots/plots.h and
// validate's heat maps), drawn with OpenCV's Hershey font: titles that always fit the
// canvas (wrapped at spaces, long words shortened in the middle with "..."), ticks and
// labels in image pixels around a plot area, and legend rows of swatch + label.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace decal {

constexpr double kTitleFontScale = 0.6;
constexpr double kLabelFontScale = 0.45;  // legend labels
constexpr double kTickFontScale = 0.4;    // axis tick labels
constexpr int kAxisLeft = 58;             // px left of the plot area for the y tick labels
constexpr int kAxisBottom = 42;           // px below the plot area for the x ticks, labels and caption
constexpr int kLegendRow = 22;            // px per legend row

// Width in px of `text` drawn with the plots' font at `font_scale`.
int text_width(const std::string& text, double font_scale);

// `text` itself when it is at most `max_width` px wide, otherwise its start and end joined
// by "..." (the end of an image name usually tells views apart).
std::string ellipsize(const std::string& text, double font_scale, int max_width);

// `text` broken at spaces into lines of at most `max_width` px; words that alone are wider
// are ellipsized; past `max_lines` the rest goes into the last line, ellipsized.
std::vector<std::string> wrap_text(const std::string& text, double font_scale, int max_width, int max_lines = 3);

// Height of a title band for `lines` lines of title, including the room for the y-axis
// caption just above the plot area.
int title_band_height(int lines);

// Draws the wrapped title lines at the top of `img`, starting at column `x`.
void draw_title(cv::Mat& img, const std::vector<std::string>& lines, int x = 10);

// A round step (1, 2, 5 x 10^k) giving about `target` ticks over `span`.
double tick_step(double span, int target);

// A frame around `area` (a rectangle of `img`) with ticks and labels in image pixels along
// its left and bottom borders: the area's left and right edges are at pixel coordinates
// x0, x1, its top and bottom edges at y0, y1. The captions say that the unit is px.
void draw_pixel_axes(cv::Mat& img, const cv::Rect& area, double x0, double x1, double y0, double y1);

struct LegendEntry {
  enum Kind { kBox, kOutline, kLine, kArrow, kDot, kDashed, kText } kind = kBox;
  cv::Scalar colour;
  std::string label;
  double length = 24;  // swatch length in px (kLine, kArrow, kDashed)
  int thickness = 1;
  bool on_dark = false;  // a dark backdrop behind the swatch (for white swatches)
};

// Lays the entries out in rows from `origin` (top-left) within `max_width` px and draws them
// when `img` is not null; returns the height used. `cell_width` > 0 puts the entries in
// columns of that width (labels ellipsized to fit), 0 lets each take its own width.
int draw_legend(cv::Mat* img, cv::Point origin, int max_width, const std::vector<LegendEntry>& entries,
                int cell_width = 0);

}  // namespace decal

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera/registry.h"
#include "core/imaging/plot_frame.h"
#include "core/imaging/plots.h"

using namespace decal;

namespace {

// Pixels of one BGR colour (within +-tol per channel) in `img`.
int count_colour(const cv::Mat& img, cv::Vec3b c, int tol = 40) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) < tol && std::abs(p[1] - c[1]) < tol && std::abs(p[2] - c[2]) < tol) ++n;
    }
  return n;
}

int count_not_white(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (img.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255)) ++n;
  return n;
}

bool dark(const cv::Vec3b& p) { return p[0] < 100 && p[1] < 100 && p[2] < 100; }

// Rows of the axes' frame: the longest dark run of the column just left of the plot area.
std::pair<int, int> frame_rows(const cv::Mat& img) {
  int top = -1, bottom = -1;
  for (int y = 0, start = 0; y < img.rows; ++y) {
    if (!dark(img.at<cv::Vec3b>(y, kAxisLeft - 1))) {
      start = y + 1;
      continue;
    }
    if (y - start > bottom - top) top = start, bottom = y;
  }
  return {top, bottom};
}

// The longest horizontal run of pixels satisfying `pred` in rows [y0, y1).
template <class Pred>
int longest_run(const cv::Mat& img, int y0, int y1, Pred pred) {
  int best = 0;
  for (int y = std::max(y0, 0); y < std::min(y1, img.rows); ++y)
    for (int x = 0, run = 0; x < img.cols; ++x) {
      run = pred(img.at<cv::Vec3b>(y, x)) ? run + 1 : 0;
      best = std::max(best, run);
    }
  return best;
}

// The HSV hue ramp the residual plot colours views with.
cv::Vec3b view_bgr(size_t v, size_t n) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<double>(170 * v / n), 230, 200)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

struct Scene {
  Board board = make_uniform_board(10, 8, 20.0, "mm");
  Calibration cal;
  Observations obs;
};

// A 640x480 barrel lens seeing the board from `views` poses, with noise and one gross outlier.
Scene make_scene(int views, const std::function<std::string(int)>& name) {
  Scene s;
  Calibration& cal = s.cal;
  cal.camera.image_width = 640;
  cal.camera.image_height = 480;
  cal.camera.K = cv::Matx33d(400, 0, 319.5, 0, 400, 239.5, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("poly-r2", {-0.25});  // barrel: corrected points move out
  CorrectionStats cs;
  cs.kind = "paper";
  cs.cai_radius_px = 120;
  cal.correction = cs;
  s.obs.width = 10;
  s.obs.height = 8;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int v = 0; v < views; ++v) {
    Pose p;
    p.rvec = cv::Vec3d(0.2 * (v % 2), -0.2 * ((v / 2) % 2), 0.05 * (v % 4));
    p.tvec = cv::Vec3d(-100 + 20 * (v % 4), -70 + (v / 4) % 5, 330);
    cal.poses.push_back(p);
    View view;
    view.name = name(v);
    for (int i = 0; i < s.board.size(); ++i) {
      cv::Point2d q = *cal.project_board(p, s.board.points[i]) + cv::Point2d(noise(rng), noise(rng));
      if (i == 17 && v == 2) q += cv::Point2d(25, 10);  // one gross outlier
      view.points.push_back(q);
      view.weights.push_back(1.0);
    }
    s.obs.views.push_back(view);
  }
  return s;
}

std::string plot_dir(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() / name).string();
  std::filesystem::remove_all(dir);
  return dir;
}

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST_CASE("plots: three PNGs of the expected size with residuals, outliers and the CAI circle", "[plots]") {
  const Scene s = make_scene(4, [](int v) { return "v" + std::to_string(v); });
  const std::string dir = plot_dir("decal-plots-test");
  const auto paths = write_plots(dir, s.cal, s.board, s.obs);
  REQUIRE(paths.size() == 3);
  for (const auto& p : paths) {
    INFO(p);
    REQUIRE(std::filesystem::exists(p));
    CHECK(std::filesystem::file_size(p) > 5000);
  }
  const cv::Mat res = cv::imread(dir + "/residuals.png");
  const cv::Mat mag = cv::imread(dir + "/residual_magnitude.png");
  const cv::Mat dist = cv::imread(dir + "/distortion.png");
  CHECK(res.cols == kPlotWidth);
  CHECK(mag.cols == kPlotWidth);
  CHECK(dist.cols == kPlotWidth);
  // the imager 640x480 between the axes (kPlotWidth - kAxisLeft - 16 px wide) keeps its aspect
  const auto [rt, rb] = frame_rows(res);
  CHECK(rb - rt - 1 == Approx(480.0 * (kPlotWidth - kAxisLeft - 16) / 640).margin(1.5));
  // barrel distortion: the corrected points spread beyond the imager, so the region is
  // larger than it and its aspect stays near the imager's
  const auto [dt, db] = frame_rows(dist);
  CHECK(db - dt > 700);
  CHECK(count_colour(res, {200, 0, 200}) > 20);  // the outlier vector, magenta
  CHECK(count_colour(dist, {0, 160, 0}) > 200);  // the CAI circle
  CHECK(count_colour(dist, {0, 0, 220}) > 500);  // corrected points
  CHECK(count_colour(dist, {200, 60, 0}) > 200); // detected points (partly under the red)
  // no temporary files left
  for (const auto& e : std::filesystem::directory_iterator(dir))
    CHECK(e.path().filename().string().rfind(".decal-", 0) == std::string::npos);
  // deterministic: the same input gives the same bytes
  const std::string again = plot_dir("decal-plots-test-again");
  write_plots(again, s.cal, s.board, s.obs);
  for (const char* f : {"/residuals.png", "/residual_magnitude.png", "/distortion.png"}) {
    INFO(f);
    CHECK(bytes_of(dir + f) == bytes_of(again + f));
  }
}

TEST_CASE("plots: pixel axes, the view legend, the no-data grey and the distortion arrow scale", "[plots]") {
  const Scene s = make_scene(4, [](int v) { return "view" + std::to_string(v) + ".png"; });
  const std::string dir = plot_dir("decal-plots-legend");
  write_plots(dir, s.cal, s.board, s.obs);
  for (const char* f : {"/residuals.png", "/residual_magnitude.png", "/distortion.png"}) {
    INFO(f);
    const cv::Mat img = cv::imread(dir + f);
    const auto [top, bottom] = frame_rows(img);
    REQUIRE(top > 30);                            // below the title band
    REQUIRE(bottom < img.rows - kAxisBottom);    // the x axis band and the legend below
    // y tick labels left of the frame, x tick labels and caption below it
    CHECK(count_not_white(img(cv::Rect(0, top, kAxisLeft - 8, bottom - top))) > 150);
    CHECK(count_not_white(img(cv::Rect(kAxisLeft, bottom + 6, kPlotWidth - kAxisLeft - 20, kAxisBottom - 6))) > 300);
    // the legend band holds something
    CHECK(count_not_white(img(cv::Rect(0, bottom + kAxisBottom, kPlotWidth, img.rows - bottom - kAxisBottom))) > 500);
  }
  {  // one swatch of each view's colour in the legend
    const cv::Mat res = cv::imread(dir + "/residuals.png");
    const int band = frame_rows(res).second + kAxisBottom;
    const cv::Mat legend = res(cv::Rect(0, band, res.cols, res.rows - band));
    for (size_t v = 0; v < 4; ++v) {
      INFO("view " << v);
      CHECK(count_colour(legend, view_bgr(v, 4), 20) >= 150);
    }
  }
  {  // the 4 views leave cells without corners: grey, explained by a grey legend box
    const cv::Mat mag = cv::imread(dir + "/residual_magnitude.png");
    const auto [top, bottom] = frame_rows(mag);
    CHECK(count_colour(mag(cv::Rect(kAxisLeft, top + 1, 500, bottom - top - 1)), {210, 210, 210}, 6) > 5000);
    const int band = bottom + kAxisBottom;
    CHECK(count_colour(mag(cv::Rect(0, band, mag.cols, mag.rows - band)), {210, 210, 210}, 6) >= 150);
  }
  {  // the reference arrow is as long as the distortion it names, at the plot's scale
    const cv::Mat dist = cv::imread(dir + "/distortion.png");
    const auto [top, bottom] = frame_rows(dist);
    // the image outline's top and bottom edges: the longest dark runs inside the frame (an
    // anti-aliased 1 px line spreads over two rows: their darkness adds up to about 255)
    int outline = 0;
    for (int y = top + 2; y + 1 < bottom - 1; ++y)
      for (int x = kAxisLeft, run = 0; x < dist.cols; ++x) {
        auto darkness = [&](int yy) {
          const auto p = dist.at<cv::Vec3b>(yy, x);
          return 255 - std::min({p[0], p[1], p[2]});
        };
        run = darkness(y) + darkness(y + 1) > 200 ? run + 1 : 0;
        outline = std::max(outline, run);
      }
    const double canvas_per_px = outline / 640.0;
    REQUIRE(canvas_per_px > 0.5);
    REQUIRE(canvas_per_px < 1.6);
    const double ref_px = distortion_reference_px(canvas_per_px);
    CHECK(ref_px * canvas_per_px > 40);
    CHECK(ref_px * canvas_per_px <= 150);
    const int arrow = longest_run(dist, bottom + kAxisBottom, dist.rows, [](const cv::Vec3b& p) {
      return std::abs(p[0] - 160) < 40 && std::abs(p[1] - 160) < 40 && std::abs(p[2] - 160) < 40;
    });
    CHECK(arrow == Approx(ref_px * canvas_per_px).margin(4));
  }
}

TEST_CASE("plots: 300-character image names and 100 views stay inside the canvas", "[plots]") {
  // long names, distinct at their ends
  const Scene s = make_scene(100, [](int v) { return std::string(290, 'n') + "_" + std::to_string(1000 + v) + ".png"; });
  const std::string dir = plot_dir("decal-plots-long");
  write_plots(dir, s.cal, s.board, s.obs);
  for (const char* f : {"/residuals.png", "/residual_magnitude.png", "/distortion.png"}) {
    INFO(f);
    const cv::Mat img = cv::imread(dir + f);
    // nothing clipped at the right edge: the last columns stay white
    CHECK(count_not_white(img(cv::Rect(img.cols - 6, 0, 6, img.rows))) == 0);
  }
  // the view legend collapses to a colour strip: at most 3 rows below the key row
  const cv::Mat res = cv::imread(dir + "/residuals.png");
  CHECK(res.rows - frame_rows(res).second - kAxisBottom <= 5 * kLegendRow);
  // the title: wrapped, the name shortened in the middle, every line fits
  const std::string title = "distortion (poly-r2): the field over the image and the corners of " + s.obs.views[7].name;
  const auto lines = wrap_text(title, kTitleFontScale, kPlotWidth - 20);
  REQUIRE(!lines.empty());
  CHECK(lines.size() <= 3);
  for (const auto& l : lines) CHECK(text_width(l, kTitleFontScale) <= kPlotWidth - 20);
  CHECK(lines.back().find("...") != std::string::npos);
  CHECK(lines.back().find("_1007.png") != std::string::npos);  // the distinguishing end is kept
  CHECK(text_width(ellipsize(std::string(300, 'x'), kLabelFontScale, 200), kLabelFontScale) <= 200);
  CHECK(ellipsize("short", kLabelFontScale, 200) == "short");
}

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "core/imaging/plots.h"

using namespace decal;

namespace {

// Pixels of one BGR colour (within +-40 per channel).
int count_colour(const cv::Mat& img, cv::Vec3b c) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) < 40 && std::abs(p[1] - c[1]) < 40 && std::abs(p[2] - c[2]) < 40) ++n;
    }
  return n;
}

}  // namespace

TEST_CASE("plots: three PNGs of the expected size with residuals, outliers and the CAI circle", "[plots]") {
  const Board board = make_uniform_board(10, 8, 20.0, "mm");
  Calibration cal;
  cal.image_width = 640;
  cal.image_height = 480;
  cal.K = cv::Matx33d(400, 0, 319.5, 0, 400, 239.5, 0, 0, 1);
  cal.distortion = make_distortion_model("poly-r2", {-0.25});  // barrel: corrected points move out
  CorrectionStats cs;
  cs.kind = "paper";
  cs.cai_radius_px = 120;
  cal.correction = cs;
  Observations obs;
  obs.width = 10;
  obs.height = 8;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int v = 0; v < 4; ++v) {
    Pose p;
    p.rvec = cv::Vec3d(0.2 * (v % 2), -0.2 * (v / 2), 0.05 * v);
    p.tvec = cv::Vec3d(-100 + 20 * v, -70, 330);
    cal.poses.push_back(p);
    View view;
    view.name = "v" + std::to_string(v);
    for (int i = 0; i < board.size(); ++i) {
      cv::Point2d q = *cal.project_board(p, board.points[i]) + cv::Point2d(noise(rng), noise(rng));
      if (i == 17 && v == 2) q += cv::Point2d(25, 10);  // one gross outlier
      view.points.push_back(q);
      view.weights.push_back(1.0);
    }
    obs.views.push_back(view);
  }
  const std::string dir = (std::filesystem::temp_directory_path() / "decal-plots-test").string();
  std::filesystem::remove_all(dir);
  const auto paths = write_plots(dir, cal, board, obs);
  REQUIRE(paths.size() == 3);
  for (const auto& p : paths) {
    INFO(p);
    REQUIRE(std::filesystem::exists(p));
    CHECK(std::filesystem::file_size(p) > 5000);
  }
  const cv::Mat res = cv::imread(dir + "/residuals.png");
  const cv::Mat mag = cv::imread(dir + "/residual_magnitude.png");
  const cv::Mat dist = cv::imread(dir + "/distortion.png");
  // imager 640x480 drawn 1200 wide + the 40 px title band
  CHECK(res.cols == kPlotWidth);
  CHECK(res.rows == 900 + 40);
  CHECK(mag.cols == kPlotWidth);
  CHECK(mag.rows == 900 + 40);
  CHECK(dist.cols == kPlotWidth);
  // barrel distortion: the corrected points spread beyond the imager, so the region is
  // larger than it and its aspect stays near the imager's
  CHECK(dist.rows > 600);
  CHECK(count_colour(res, {200, 0, 200}) > 20);  // the outlier vector, magenta
  CHECK(count_colour(dist, {0, 160, 0}) > 200);  // the CAI circle
  CHECK(count_colour(dist, {0, 0, 220}) > 500);  // corrected points
  CHECK(count_colour(dist, {200, 60, 0}) > 200); // detected points (partly under the red)
  // no temporary files left
  for (const auto& e : std::filesystem::directory_iterator(dir))
    CHECK(e.path().filename().string().rfind(".decal-", 0) == std::string::npos);
}

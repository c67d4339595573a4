// The cv::fisheye K and D of a fisheye calibration: the stated fit figures are those an OpenCV
// program gets from cv::fisheye::projectPoints with fisheye_camera_matrix and
// fisheye_distortion_coefficients; exact for kannala-brandt; none for a narrow lens.
#include <catch2/catch.hpp>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/fisheye_fit.h"
#include "core/calibrate/opencv_fit.h"
#include "core/io/corners_io.h"
#include "support/zhang_data.h"

using namespace decal;

namespace {
// RMS and max of cv::fisheye::projectPoints(sample rays) - sample pixels.
std::pair<double, double> reevaluate(const Calibration& cal, const Observations& obs, const Calibration::FisheyeFit& f) {
  const auto s = opencv_fit_samples(cal, obs);
  std::vector<cv::Point3d> X;
  for (const auto& p : s) X.emplace_back(p.ray.x, p.ray.y, 1.0);
  std::vector<cv::Point2d> q;
  cv::fisheye::projectPoints(X, q, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), f.K, f.D);
  double sum = 0, mx = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double e = cv::norm(q[i] - s[i].pixel);
    sum += e * e;
    mx = std::max(mx, e);
  }
  return {std::sqrt(sum / s.size()), mx};
}

Observations jy(Board& board) {
  board = make_uniform_board(8, 6, 24.4, "mm");
  return read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/samples/fisheye-jy/corners.vnl", 8, 6);
}
}  // namespace

TEST_CASE("fisheye fit of a decoupled fisheye calibration is checked by cv::fisheye::projectPoints", "[fisheye]") {
  Board board;
  const Observations obs = jy(board);
  CalibrateOptions o;
  o.method = "decoupled";
  const Calibration cal = calibrate(board, obs, {1280, 800}, o);
  REQUIRE(cal.fisheye_fit);
  const auto& f = *cal.fisheye_fit;
  CHECK_FALSE(f.exact);
  CHECK(f.K(0, 1) == 0.0);
  const auto [rms, mx] = reevaluate(cal, obs, f);
  CHECK(rms == Approx(f.rms_px).epsilon(1e-6));
  CHECK(mx == Approx(f.max_px).epsilon(1e-6));
  // measured 0.39 / 1.15 px (the division model's own centre is off the principal point)
  CHECK(f.rms_px < 0.6);
  CHECK(f.max_px < 2.0);
  // the fitted focal is the lens's: within 2 % of the native one
  CHECK(std::abs(f.K(0, 0) / cal.camera.K(0, 0) - 1) < 0.02);
}

TEST_CASE("fisheye fit: kannala-brandt is copied exactly, a narrow lens gets none", "[fisheye]") {
  Board board;
  const Observations obs = jy(board);
  CalibrateOptions o;
  o.method = "zhang";
  o.model = "kannala-brandt";
  const Calibration cal = calibrate(board, obs, {1280, 800}, o);
  REQUIRE(cal.fisheye_fit);
  CHECK(cal.fisheye_fit->exact);
  CHECK(cal.fisheye_fit->D == cal.camera.distortion->params());
  CHECK(cal.fisheye_fit->rms_px < 1e-9);
  CHECK(reevaluate(cal, obs, *cal.fisheye_fit).second < 1e-6);

  const auto z = test::load_zhang_msr();  // about 30 degrees off the axis at most
  CalibrateOptions oz;
  oz.method = "zhang";
  const Calibration narrow = calibrate(z.board, z.obs, {640, 480}, oz);
  REQUIRE(narrow.incidence_range_deg);
  CHECK((*narrow.incidence_range_deg)[1] < kFisheyeFitDeg);
  CHECK_FALSE(narrow.fisheye_fit);
}

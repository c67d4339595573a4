// The exports' fit errors against known lenses: a kannala-brandt camera goes to ROS as
// equidistant exactly (~0 px as image_geometry reads it); a stereographic lens (the division
// model's l1 = -1/4 in the normalized domain, exactly) goes to ROS with a nonzero error that
// an independent evaluation through the lens' own law reproduces; --for's table and its gate.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/consumers.h"
#include "core/calibrate/export_fit.h"
#include "core/calibrate/fisheye_fit.h"
#include "core/calibrate/gates.h"
#include "core/calibrate/opencv_fit.h"
#include "core/camera/registry.h"
#include "core/error.h"

using namespace decal;

namespace {

constexpr double kF = 300, kCx = 640, kCy = 400;

// One view whose four corners span the pixels within `half_w` x `half_h` of the centre: the
// observed region is that rectangle.
Observations rectangle(double half_w, double half_h) {
  Observations obs;
  obs.width = 2;
  obs.height = 2;
  View v;
  v.name = "box";
  v.points = {{kCx - half_w, kCy - half_h}, {kCx + half_w, kCy - half_h}, {kCx - half_w, kCy + half_h},
              {kCx + half_w, kCy + half_h}};
  v.weights = {1, 1, 1, 1};
  obs.views.push_back(v);
  return obs;
}

Calibration camera(const std::string& model, const std::vector<double>& params) {
  Calibration cal;
  cal.camera.K = cv::Matx33d(kF, 0, kCx, 0, kF, kCy, 0, 0, 1);
  cal.camera.distortion = make_distortion_model(model, params);
  cal.camera.image_width = 1280;
  cal.camera.image_height = 800;
  cal.rms = 0.2;
  return cal;
}

// Stereographic: pixel radius 2 f tan(theta / 2).
cv::Point2d stereographic_pixel(const cv::Point3d& X) {
  const double r = std::hypot(X.x, X.y), theta = std::atan2(r, X.z);
  const double rd = 2 * kF * std::tan(theta / 2);
  return {kCx + (r > 0 ? rd * X.x / r : 0), kCy + (r > 0 ? rd * X.y / r : 0)};
}
cv::Point2d stereographic_ray(const cv::Point2d& q) {  // X/Z, Y/Z
  const double dx = q.x - kCx, dy = q.y - kCy, rd = std::hypot(dx, dy);
  if (rd == 0) return {0, 0};
  const double theta = 2 * std::atan(rd / (2 * kF)), ru = std::tan(theta);
  return {ru * dx / rd, ru * dy / rd};
}

}  // namespace

TEST_CASE("a kannala-brandt camera goes to ROS as equidistant, exact as image_geometry reads it", "[export_fit]") {
  Calibration cal = camera("kannala-brandt", {-0.02, 0.003, -0.001, 0.0002});
  const Observations obs = rectangle(360, 240);  // to ~83 degrees off the axis in the corners
  const RosDistortion ros = ros_distortion(cal, obs);
  CHECK(ros.model == "equidistant");
  CHECK(ros.exact);
  CHECK(ros.D == cal.camera.distortion->params());
  CHECK(ros.max_px < 1e-6);
  const std::string text = format_ros_camera_info(cal, "cam", std::nullopt, ros);
  CHECK(text.find("distortion_model: equidistant\n") != std::string::npos);
}

TEST_CASE("a stereographic lens' ROS fit errs as an independent evaluation through its own law says", "[export_fit]") {
  // The division model with l1 = -1/4 (normalized domain) is the stereographic lens exactly.
  Calibration cal = camera("division", {-0.25, 0.0});
  const Observations obs = rectangle(360, 240);  // to ~72 degrees off the axis in the corners
  REQUIRE(cal.camera.project(cv::Point3d(0.3, -0.2, 1.0)));
  CHECK(cv::norm(*cal.camera.project(cv::Point3d(0.3, -0.2, 1.0)) - stereographic_pixel({0.3, -0.2, 1.0})) < 1e-9);
  const OpenCVFit fit = fit_opencv8(cal, obs);
  cal.opencv8 = fit.coeffs;
  cal.opencv_fit_rms_px = fit.rms_px;
  cal.opencv_fit_max_px = fit.max_px;
  const auto samples = opencv_fit_samples(cal, obs);
  REQUIRE(samples.size() > 1000);

  // rational_polynomial, judged independently: cv::projectPoints of the law's rays and
  // cv::undistortPoints of the pixels, measured through the law.
  const ReadBackError rational = ros_read_back_error(cal, "rational_polynomial", cal.camera.K, cal.opencv8, samples);
  double sum = 0, mx = 0;
  for (const auto& s : samples) {
    const cv::Point2d x = stereographic_ray(s.pixel);
    std::vector<cv::Point2d> q, u;
    cv::projectPoints(std::vector<cv::Point3d>{{x.x, x.y, 1}}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(cal.camera.K),
                      cv::Mat(cal.opencv8), q);
    cv::undistortPoints(std::vector<cv::Point2d>{s.pixel}, u, cv::Mat(cal.camera.K), cv::Mat(cal.opencv8));
    const double e = std::max(cv::norm(q[0] - s.pixel), cv::norm(stereographic_pixel({u[0].x, u[0].y, 1}) - s.pixel));
    sum += e * e;
    mx = std::max(mx, e);
  }
  CHECK(rational.max_px == Approx(mx).epsilon(1e-6));
  CHECK(rational.rms_px == Approx(std::sqrt(sum / samples.size())).epsilon(1e-6));
  CHECK(rational.max_px > 0.01);  // OpenCV's law does not hold tan(2 atan(r / 2f)) exactly

  // With the fisheye fit there, ROS gets whichever reads back better: here cv::fisheye's law,
  // whose odd polynomial in theta holds 2 tan(theta / 2) far closer than the rational one
  // (cv::fisheye::undistortPoints clamps theta_d = r / f at 90 degrees: the region stays below).
  cal.incidence_range_deg = cv::Vec2d(0, 72);
  cal.fisheye_fit = fit_fisheye(cal, obs);
  REQUIRE(cal.fisheye_fit);
  const RosDistortion ros = ros_distortion(cal, obs);
  CHECK(ros.model == "equidistant");
  CHECK_FALSE(ros.exact);
  CHECK(ros.max_px < rational.max_px);
  CHECK(ros.max_px == Approx(ros_read_back_error(cal, "equidistant", ros.K, ros.D, samples).max_px));
  const std::string text = format_ros_camera_info(cal, "cam", std::nullopt, ros);
  CHECK(text.find("distortion_model: equidistant\n# distortion_coefficients: cv::fisheye's law") != std::string::npos);
  CHECK(text.find("camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" + yaml11_number(ros.K(0, 0))) != std::string::npos);

  // The exports' lines and warnings: the ROS export errs past 2 x RMS 0.2 px only if its max does.
  const auto fits = export_fits(cal, ros, std::nullopt);
  REQUIRE(fits.size() == 3);
  CHECK(fits[2].consumer == Consumer::Ros);
  CHECK(export_misleads(fits[0], cal) == (fit.max_px > 0.4));
  CHECK(export_fit_line(fits[2]).rfind("export ROS camera_info (fit equidistant, as image_geometry reads it): RMS ", 0) == 0);
}

TEST_CASE("for-consumers: the models each loads exactly, and bad values", "[export_fit]") {
  CHECK(parse_consumers({"ros,mrcal", "ros"}) == std::vector<Consumer>{Consumer::Ros, Consumer::Mrcal});
  CHECK_THROWS_WITH(parse_consumers({"ros,matlab"}), "--for: 'matlab' is not one of opencv, opencv-fisheye, ros, mrcal");
  CHECK_THROWS_AS(parse_consumers({"ros,"}), InputError);
  CHECK(models_loaded_by_all({Consumer::Ros, Consumer::OpenCVFisheye}) == std::vector<std::string>{"kannala-brandt"});
  CHECK(models_loaded_by_all({Consumer::Mrcal, Consumer::Ros}).front() == "opencv8");
  CHECK(models_loaded_by_all({Consumer::Mrcal, Consumer::OpenCVFisheye}).empty());
  // every model the table names is one the registry knows, and exact where it says so
  for (Consumer c : {Consumer::OpenCV, Consumer::OpenCVFisheye, Consumer::Ros, Consumer::Mrcal})
    for (const auto& m : models_loaded_exactly(c)) {
      const auto model = make_distortion_model(m);
      CHECK((model->opencv8_equivalent() || model->fisheye_equivalent()));
    }
}

TEST_CASE("the export-error gate judges the worst export", "[export_fit][gates]") {
  Calibration cal;
  CHECK_THROWS_WITH(check_gate_limit({Gate::MaxExportError, 0}), "--max-export-error: must be positive");
  CHECK(std::string(gate_flag(Gate::MaxExportError)) == "max-export-error");
  CHECK_THROWS_WITH(judge_gates(cal, {{Gate::MaxExportError, 1.0}}),
                    "quality gate failed: export fit error nan px > --max-export-error 1.0000 px (outputs written)");
  cal.worst_export_fit_px = 0.8;
  CHECK_NOTHROW(judge_gates(cal, {{Gate::MaxExportError, 1.0}}));
  cal.worst_export_fit_px = 21.3;
  CHECK_THROWS_WITH(judge_gates(cal, {{Gate::MaxExportError, 1.0}}),
                    "quality gate failed: export fit error 21.3000 px > --max-export-error 1.0000 px (outputs written)");
}

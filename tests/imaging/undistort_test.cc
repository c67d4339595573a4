// Undistortion maps: the identity without distortion; OpenCV's own maps and
// getOptimalNewCameraMatrix for an OpenCV-8 camera (OpenCV's left_intrinsics.yml); the remap
// of a synthetic division-model image lands on the pattern drawn in the pin-hole's pixels;
// a lens whose valid domain ends inside the image has no alpha camera, only a field of view.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/camera/registry.h"
#include "core/camera/model.h"
#include "core/imaging/undistort.h"
#include "core/io/calibration_yaml.h"

using namespace decal;

namespace {

const cv::Size kSize(640, 480);

Calibration pinhole(double f) {
  Calibration cal;
  cal.camera.image_width = kSize.width;
  cal.camera.image_height = kSize.height;
  cal.camera.K = cv::Matx33d(f, 0, 318, 0, f * 1.01, 243, 0, 0, 1);
  return cal;
}

// A stereographic lens of focal f as decal's division model (exact: l1 = -L^2 / (4 f^2),
// L = 1000 px), centre at the principal point: its valid disc ends at r = 2 f (90 degrees).
Calibration stereographic(double f) {
  Calibration cal = pinhole(f);
  cal.camera.K(1, 1) = f;
  cal.camera.distortion = make_distortion_model("division", {-1e6 / (4 * f * f)}, DistortionModel::Domain::Pixel,
                                         cv::Point2d(cal.camera.K(0, 2), cal.camera.K(1, 2)));
  return cal;
}

double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  double m = 0;
  cv::minMaxLoc(cv::abs(a - b), nullptr, &m);
  return m;
}

double pattern(double u, double v) { return 128 + 60 * std::sin(u / 9.0) * std::cos(v / 11.0); }

}  // namespace

TEST_CASE("undistort: no distortion gives back K and the identity maps", "[undistort]") {
  const Calibration cal = pinhole(500);
  for (double alpha : {0.0, 0.5, 1.0}) {
    const auto K = alpha_camera_matrix(cal, kSize, alpha);
    REQUIRE(K);
    for (int i = 0; i < 9; ++i) CHECK(std::abs(K->val[i] - cal.camera.K.val[i]) < 1e-9);
  }
  const UndistortMaps m = undistort_maps(cal, cal.camera.K, kSize);
  REQUIRE(m.map1.type() == CV_32FC1);
  REQUIRE(m.map1.size() == kSize);
  cv::Mat u(kSize, CV_32FC1), v(kSize, CV_32FC1);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      u.at<float>(y, x) = static_cast<float>(x);
      v.at<float>(y, x) = static_cast<float>(y);
    }
  CHECK(max_abs_diff(m.map1, u) < 1e-4);
  CHECK(max_abs_diff(m.map2, v) < 1e-4);
}

TEST_CASE("undistort: an OpenCV-8 camera gets OpenCV's maps and alpha cameras", "[undistort]") {
  const Calibration cal =
      read_calibration_yaml(std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left/original/left_intrinsics.yml");
  REQUIRE(cal.camera.distortion);
  const std::vector<double> coefficients = cal.camera.distortion->params();
  const cv::Mat K(cal.camera.K), D(coefficients);
  for (double alpha : {0.0, 1.0}) {
    const auto ours = alpha_camera_matrix(cal, kSize, alpha);
    REQUIRE(ours);
    const cv::Matx33d cv_K = cv::getOptimalNewCameraMatrix(K, D, kSize, alpha);
    // OpenCV 4.6 maps 9 border samples 0..W onto 0..W-1 (f smaller by (W-1)/W = 0.16 %):
    // measured 0.18 / 0.29 % in f, 0.6 px in c.
    INFO("alpha " << alpha << ": decal fx " << (*ours)(0, 0) << " fy " << (*ours)(1, 1) << ", OpenCV " << cv_K(0, 0)
                  << " " << cv_K(1, 1));
    CHECK(std::abs((*ours)(0, 0) / cv_K(0, 0) - 1) < 4e-3);
    CHECK(std::abs((*ours)(1, 1) / cv_K(1, 1) - 1) < 4e-3);
    CHECK(std::abs((*ours)(0, 2) - cv_K(0, 2)) < 1);
    CHECK(std::abs((*ours)(1, 2) - cv_K(1, 2)) < 1);
    // Maps to that camera: OpenCV's initUndistortRectifyMap evaluates the same forward model.
    const UndistortMaps m = undistort_maps(cal, *ours, kSize);
    cv::Mat m1, m2;
    cv::initUndistortRectifyMap(K, D, cv::Mat(), cv::Mat(*ours), kSize, CV_32FC1, m1, m2);
    CHECK(max_abs_diff(m.map1, m1) < 1e-4);
    CHECK(max_abs_diff(m.map2, m2) < 1e-4);
  }
  // alpha = 0 keeps only source pixels, alpha = 1 every one: the maps' ranges say so.
  const UndistortMaps inner = undistort_maps(cal, *alpha_camera_matrix(cal, kSize, 0), kSize);
  const UndistortMaps outer = undistort_maps(cal, *alpha_camera_matrix(cal, kSize, 1), kSize);
  double lo, hi;
  cv::minMaxLoc(inner.map1, &lo, &hi);
  CHECK(lo > -0.01);
  CHECK(hi < kSize.width - 1 + 0.01);
  cv::minMaxLoc(outer.map1, &lo, &hi);
  CHECK(lo < -2);  // parts of the output lie outside the source (-4.5 px here)
}

TEST_CASE("undistort: remap of a distorted image reproduces the pin-hole image", "[undistort]") {
  const Calibration cal = stereographic(300);
  const auto new_K = alpha_camera_matrix(cal, kSize, 0.0);
  REQUIRE(new_K);
  // The source image as the lens takes it: source pixel q shows the pattern at the new
  // camera's pixel of the ray through q.
  cv::Mat src(kSize, CV_32FC1);
  int unprojected = 0;
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      if (const auto ray = cal.unproject(cv::Point2d(x, y))) {
        const cv::Point2d p = apply_K(*new_K, *ray);
        src.at<float>(y, x) = static_cast<float>(pattern(p.x, p.y));
        ++unprojected;
      }
  REQUIRE(unprojected == kSize.area());
  const cv::Mat out = remap_image(src, undistort_maps(cal, *new_K, kSize));
  REQUIRE(out.size() == kSize);
  double sum = 0, worst = 0;
  int n = 0;
  for (int y = 2; y < kSize.height - 2; ++y)
    for (int x = 2; x < kSize.width - 2; ++x) {
      const double e = std::abs(out.at<float>(y, x) - pattern(x, y));
      sum += e;
      worst = std::max(worst, e);
      ++n;
    }
  INFO("mean " << sum / n << " max " << worst << " (pattern amplitude 60)");
  CHECK(sum / n < 0.3);
  CHECK(worst < 3);
}

TEST_CASE("undistort: a lens seeing 90 degrees inside the image needs a field of view", "[undistort]") {
  // f = 150: the valid disc (90 degrees) ends at 300 px, the image corners are 400 px out.
  const Calibration cal = stereographic(150);
  CHECK_FALSE(alpha_camera_matrix(cal, kSize, 0.0));
  CHECK_FALSE(alpha_camera_matrix(cal, kSize, 1.0));
  const cv::Matx33d K = fov_camera_matrix(kSize, 120);
  CHECK(K(0, 0) == Approx(320 / std::tan(60 * CV_PI / 180)).epsilon(1e-12));
  CHECK(K(1, 1) == K(0, 0));
  CHECK(K(0, 2) == 319.5);
  CHECK(K(1, 2) == 239.5);
  const UndistortMaps m = undistort_maps(cal, K, kSize);
  // Output pixel (0, 240): the ray of the new pin-hole, theta off axis, lands where the
  // stereographic lens puts it, r = 2 f tan(theta / 2) from the principal point (318, 243).
  const double x = (0 - K(0, 2)) / K(0, 0), y = (240 - K(1, 2)) / K(1, 1);
  const double theta = std::atan(std::hypot(x, y)), r = 2 * 150 * std::tan(theta / 2);
  CHECK(m.map1.at<float>(240, 0) == Approx(318 + r * x / std::hypot(x, y)).margin(1e-3));
  CHECK(m.map2.at<float>(240, 0) == Approx(243 + r * y / std::hypot(x, y)).margin(1e-3));
  CHECK_THROWS(fov_camera_matrix(kSize, 180));
  CHECK_THROWS(fov_camera_matrix(kSize, 0));
}

TEST_CASE("undistort: rays the model cannot project map to -1", "[undistort]") {
  // A small imager (160 x 120, f = 40) keeps this quick. A pincushion division model
  // (l1 > 0) is one-to-one only out to 100 px from its centre, the image of 50 px of ideal
  // radius (51 degrees): the rays of a 170-degree pin-hole's corners have no pixel.
  const cv::Size size(160, 120);
  Calibration cal;
  cal.camera.image_width = size.width;
  cal.camera.image_height = size.height;
  cal.camera.K = cv::Matx33d(40, 0, 80, 0, 40, 60, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("division", {100.0}, DistortionModel::Domain::Pixel, cv::Point2d(80, 60));
  const cv::Matx33d K = fov_camera_matrix(size, 170);
  const UndistortMaps m = undistort_maps(cal, K, size);
  CHECK(m.map1.at<float>(0, 0) == -1.f);
  CHECK(m.map2.at<float>(0, 0) == -1.f);
  // Near the centre the model barely distorts (4 px out: 0.2 %): the pin-hole ray's pixel.
  const double offset = 40 * 0.5 / K(0, 0);
  CHECK(m.map1.at<float>(60, 80) == Approx(80 + offset).margin(0.05));
  CHECK(m.map2.at<float>(60, 80) == Approx(60 + offset).margin(0.05));
  // The stereographic lens images every ray in front of it: no -1 at all.
  Calibration fisheye = cal;
  fisheye.camera.distortion = make_distortion_model("division", {-1e6 / (4 * 40.0 * 40.0)}, DistortionModel::Domain::Pixel,
                                             cv::Point2d(80, 60));
  double lo;
  cv::minMaxLoc(undistort_maps(fisheye, fov_camera_matrix(size, 170), size).map1, &lo, nullptr);
  CHECK(lo > 0);
}

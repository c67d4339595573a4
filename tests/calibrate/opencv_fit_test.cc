// The OpenCV 8-coefficient fit: its reported figures equal an independent re-evaluation
// with cv::projectPoints (given the full camera matrix, skew included, as an OpenCV program
// reading the YAML would; OpenCV ignores the skew); exact for poly-r2-r4 without skew;
// small for poly-r-r2 on Zhang's data.
#include <catch2/catch.hpp>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/opencv_fit.h"
#include "core/camera/registry.h"
#include "support/zhang_data.h"

using namespace decal;

namespace {
// Independent figures: project the sample rays with cv::projectPoints.
std::pair<double, double> reevaluate(const Calibration& cal, const Observations& obs, const std::vector<double>& c) {
  const auto s = opencv_fit_samples(cal, obs);
  std::vector<cv::Point3d> X;
  for (const auto& p : s) X.emplace_back(p.ray.x, p.ray.y, 1.0);
  std::vector<cv::Point2d> q;
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cal.camera.K, c, q);
  double sum = 0, mx = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double e = cv::norm(q[i] - s[i].pixel);
    sum += e * e;
    mx = std::max(mx, e);
  }
  return {std::sqrt(sum / s.size()), mx};
}
}  // namespace

TEST_CASE("opencv8 fit of poly-r-r2 is checked by cv::projectPoints", "[zhang]") {
  const auto d = test::load_zhang_msr();
  Calibration cal;
  // Table II model #3, without its skew 0.2074 first.
  cal.camera.K = cv::Matx33d(833.6623, 0.0, 303.9771, 0, 833.6982, 206.5520, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("poly-r-r2", {-0.0215, -0.1565});
  const OpenCVFit fit = fit_opencv8(cal, d.obs);
  CHECK_FALSE(fit.exact);
  CHECK(fit.samples > 500);
  const auto [rms, mx] = reevaluate(cal, d.obs, fit.coeffs);
  INFO("fit rms " << fit.rms_px << " max " << fit.max_px);
  CHECK(fit.rms_px == Approx(rms).epsilon(1e-9));
  CHECK(fit.max_px == Approx(mx).epsilon(1e-9));
  CHECK(fit.rms_px < 0.005);  // measured 0.00034 px: the two models agree inside the observed region
  CHECK(fit.max_px < 0.02);   // measured 0.0033 px
  // With Table II's skew: OpenCV drops it, and the figures say what that costs.
  cal.camera.K(0, 1) = 0.2074;
  const OpenCVFit skewed = fit_opencv8(cal, d.obs);
  const auto [rms2, mx2] = reevaluate(cal, d.obs, skewed.coeffs);
  INFO("with skew: fit rms " << skewed.rms_px << " max " << skewed.max_px);
  CHECK(skewed.rms_px == Approx(rms2).epsilon(1e-9));
  CHECK(skewed.max_px == Approx(mx2).epsilon(1e-9));
  CHECK(skewed.max_px > fit.max_px);
  CHECK(skewed.max_px < 0.2074 * 0.35);  // |skew| * max |y_d| over the observed region
}

TEST_CASE("opencv8 fit is an exact copy for poly-r2-r4 about 0", "[zhang]") {
  const auto d = test::load_zhang_msr();
  Calibration cal;
  cal.camera.K = cv::Matx33d(832.5, 0.0, 303.959, 0, 832.53, 206.585, 0, 0, 1);
  cal.camera.distortion = make_distortion_model("poly-r2-r4", {-0.228601, 0.190353});
  const OpenCVFit fit = fit_opencv8(cal, d.obs);
  CHECK(fit.exact);
  CHECK(fit.coeffs == std::vector<double>{-0.228601, 0.190353, 0, 0, 0, 0, 0, 0});
  CHECK(fit.rms_px < 1e-9);
  const auto [rms, mx] = reevaluate(cal, d.obs, fit.coeffs);
  CHECK(rms < 1e-9);
  CHECK(mx < 1e-9);
}

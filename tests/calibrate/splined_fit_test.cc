// The splined fit of a known kannala-brandt lens whose observed region reaches past 90
// degrees: the spline reproduces decal's projection over the region (measured: RMS 0.022 px,
// max 0.13 px at the rim, where the lens squeezes 95 degrees), mrcal_unproject of the fitted
// model gives decal's rays (measured: within 225 arcsec, at the rim, where a pixel spans the
// most angle; 0.13 px through decal's model), the grid holds the region, and the rule picks
// the spline only where OPENCV8 does not serve.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/calibrate/splined_fit.h"
#include "core/camera/kannala_brandt.h"
#include "core/error.h"
#include "core/io/cameramodel_io.h"
#include "validate/mrcal_api.h"

using namespace decal;

namespace {

// The BoofCV fisheye's calibration (640x720, circular image to ~95 degrees).
Calibration boofcv_like() {
  Calibration c;
  c.camera.image_width = 640;
  c.camera.image_height = 720;
  c.method = "zhang";
  c.camera.K = cv::Matx33d(189.88, 0, 318.73, 0, 189.74, 359.5, 0, 0, 1);
  auto kb = std::make_shared<KannalaBrandtModel>();
  kb->set_params({-0.01688, 0.01854, -0.00866, 0.000462});
  c.camera.distortion = kb;
  c.rms = 0.2;
  return c;
}

cv::Vec3d ray(double theta_deg, double phi_deg) {
  const double t = theta_deg * M_PI / 180, p = phi_deg * M_PI / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

cv::Point2d project(const Calibration& c, const cv::Vec3d& v) {
  const auto q = c.project(cv::Point3d(v[0], v[1], v[2]));
  REQUIRE(q);
  return *q;
}

// One "view" whose corners lie on rings up to 95 degrees off the axis: the observed region.
Observations rings(const Calibration& c, double max_deg) {
  View v;
  v.name = "rings";
  for (double t = 0; t <= max_deg + 1e-9; t += max_deg / 5)
    for (double p = 0; p < 360; p += 30) {
      v.points.push_back(project(c, ray(t, p)));
      v.weights.push_back(1);
    }
  Observations o;
  o.width = static_cast<int>(v.points.size());
  o.height = 1;
  o.views.push_back(v);
  return o;
}

}  // namespace

TEST_CASE("splined fit of kannala-brandt past 90 degrees: mrcal projects and unprojects like decal",
          "[calibrate][splined]") {
  const Calibration c = boofcv_like();
  const Observations obs = rings(c, 95);
  const SplinedFit fit = fit_splined_stereographic(c, obs);
  INFO(fit.config.lensmodel() << ": RMS " << fit.rms_px << " max " << fit.max_px << " px, " << fit.samples
                              << " samples, " << fit.iterations << " iterations");
  CHECK(fit.config.nx == 12);
  CHECK(fit.config.fov_x_deg >= 190);  // the region reaches 95 degrees along x
  CHECK(fit.samples > 900);
  CHECK(fit.rms_px < 0.03);
  CHECK(fit.max_px < 0.2);

  mrcal_lensmodel_t model;
  REQUIRE(mrcal_lensmodel_from_name(&model, fit.config.lensmodel().c_str()));
  REQUIRE(mrcal_lensmodel_num_params(&model) == static_cast<int>(fit.intrinsics.size()));

  // Rays the fit never saw, inside the region (below 94 degrees, within the corners' hull).
  std::vector<cv::Point2f> pts;
  for (const auto& p : obs.views[0].points) pts.emplace_back(float(p.x), float(p.y));
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  double max_px = 0, max_back_px = 0, max_arcsec = 0, max_theta = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const double theta = 94 * std::sqrt(U(rng));
    const cv::Vec3d v = ray(theta, 360 * U(rng));
    const cv::Point2d q = project(c, v);
    if (cv::pointPolygonTest(hull, cv::Point2f(float(q.x), float(q.y)), false) < 0) continue;
    ++n;
    max_theta = std::max(max_theta, theta);
    const mrcal_point3_t p = {{v[0], v[1], v[2]}};
    mrcal_point2_t qs;
    REQUIRE(mrcal_project(&qs, nullptr, nullptr, &p, 1, &model, fit.intrinsics.data()));
    max_px = std::max(max_px, std::hypot(qs.x - q.x, qs.y - q.y));
    const mrcal_point2_t qm = {{q.x, q.y}};
    mrcal_point3_t u;
    REQUIRE(mrcal_unproject(&u, &qm, 1, &model, fit.intrinsics.data()));
    const cv::Vec3d w = cv::normalize(cv::Vec3d(u.x, u.y, u.z));
    max_arcsec = std::max(max_arcsec, std::acos(std::min(1.0, w.dot(v))) * 180 / M_PI * 3600);
    max_back_px = std::max(max_back_px, cv::norm(project(c, w) - q));
  }
  INFO(n << " rays to " << max_theta << " deg: project max " << max_px << " px, unproject max " << max_arcsec
         << " arcsec (" << max_back_px << " px through decal's model)");
  CHECK(n > 250);
  CHECK(max_theta > 90);
  CHECK(max_px <= 1.1 * fit.max_px);
  CHECK(max_back_px <= 1.1 * fit.max_px);
  CHECK(max_arcsec < 300);

  // The file libmrcal reads: the fitted model and its stated error.
  Calibration with_region = c;
  with_region.incidence_range_deg = cv::Vec2d(0, 95);
  const std::string text = format_cameramodel_splined(with_region, fit, splined_export_reason(with_region).text);
  CHECK(text.find("# cameramodel_fit_max_px: ") != std::string::npos);
  CHECK(text.find("reach 95.0 degrees") != std::string::npos);
  mrcal_cameramodel_t* m = mrcal_read_cameramodel_string(text.c_str(), static_cast<int>(text.size()));
  REQUIRE(m);
  CHECK(m->lensmodel.type == MRCAL_LENSMODEL_SPLINED_STEREOGRAPHIC);
  CHECK(m->lensmodel.LENSMODEL_SPLINED_STEREOGRAPHIC__config.Ny == fit.config.ny);
  CHECK(m->intrinsics[4 + 2 * 12 * 5] == fit.intrinsics[4 + 2 * 12 * 5]);  // %.17g round-trips
  mrcal_free_cameramodel(&m);
}

TEST_CASE("splined fit: the rule, and the knot grid holds the samples", "[calibrate][splined]") {
  Calibration c = boofcv_like();
  c.incidence_range_deg = cv::Vec2d(1, 92);
  using Kind = SplinedReason::Kind;
  CHECK(splined_export_reason(c).kind == Kind::Incidence);  // past 80 degrees, a model that sees past 90
  c.incidence_range_deg = cv::Vec2d(1, 70);
  c.opencv_fit_max_px = 0.3;  // below 2 x RMS 0.2
  CHECK(splined_export_reason(c).kind == Kind::None);
  c.opencv_fit_max_px = 0.45;
  CHECK(splined_export_reason(c).kind == Kind::OpenCVError);
  CHECK(splined_export_reason(c).text.find("exceeds 2 x") != std::string::npos);
  c.camera.distortion.reset();  // a pinhole: OPENCV8 holds it exactly
  c.opencv_fit_max_px = 0;
  c.incidence_range_deg = cv::Vec2d(1, 85);
  CHECK(splined_export_reason(c).kind == Kind::None);

  // u_x reaches 2 tan(60/2) = 1.155, u_y 2 tan(30/2) = 0.536.
  const std::vector<RaySample> s = {{{0, 0}, ray(60, 0)}, {{0, 0}, ray(30, 90)}, {{0, 0}, ray(10, 200)}};
  const SplinedConfig g = splined_config_for(s);
  CHECK(g.fov_x_deg == 122);  // 4 atan(1.02 x 1.155 / 2) = 121.96 degrees, rounded up
  const double spacing = 2 * 2 * std::tan(122 * M_PI / 180 / 4) / (12 - 3);
  CHECK((g.ny - 3) * spacing / 2 >= 1.02 * 0.536);
  CHECK((g.ny - 4) * spacing / 2 < 1.02 * 0.536);
  CHECK(g.lensmodel() == "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=12_Ny=" + std::to_string(g.ny) + "_fov_x_deg=122");
  // More than twice as tall as wide: 2 Nx rows reaching u_y = 2 tan(70/2) = 1.400, the grid's
  // x edge widened to 1.02 x 1.400 x 9 / 21 = 0.612 (fov 4 atan(0.306) = 68.08 degrees).
  const SplinedConfig tall = splined_config_for({{{0, 0}, ray(10, 0)}, {{0, 0}, ray(70, -90)}});
  CHECK(tall.ny == 24);
  CHECK(tall.fov_x_deg == 69);
  CHECK_THROWS_AS(splined_config_for({}), NumericalError);
}

// The mrcal-style projection difference (core/calibrate/projection_diff.h), the implied-rotation
// fit and the observed region, on models known in closed form; decal's projector on rays.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/implied_rotation.h"
#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"
#include "core/calibrate/projector.h"
#include "core/camera/registry.h"
#include "core/error.h"

using namespace decal;

namespace {

Calibration pinhole(double f, cv::Size size = {640, 480}) {
  Calibration c;
  c.camera.image_width = size.width;
  c.camera.image_height = size.height;
  c.camera.K = cv::Matx33d(f, 0, (size.width - 1) / 2.0, 0, f, (size.height - 1) / 2.0, 0, 0, 1);
  return c;
}

cv::Matx33d rotation(const cv::Vec3d& axis, double deg) {
  cv::Matx33d R;
  cv::Rodrigues(cv::normalize(axis) * (deg * CV_PI / 180.0), R);
  return R;
}

}  // namespace

TEST_CASE("sample_imager matches mrcal's grid", "[projection_diff]") {
  const ImagerGrid g = sample_imager(60, std::nullopt, {640, 480});
  CHECK(g.nw == 60);
  CHECK(g.nh == 45);  // round(480/640*60)
  CHECK(g.q.front() == cv::Point2d(0, 0));
  CHECK(g.q.back().x == Approx(639));
  CHECK(g.q.back().y == Approx(479));
  CHECK(sample_imager(60, std::nullopt, {6016, 4016}).nh == 40);  // round(40.05)
  CHECK(sample_imager(60, std::nullopt, {1280, 800}).nh == 38);   // round(37.5) -> 38 (half to even)
  CHECK(sample_imager(60, std::nullopt, {1000, 750}).nh == 45);
}

TEST_CASE("implied rotation recovers a known rotation exactly", "[projection_diff]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const cv::Matx33d R = rotation({0.3, -1.0, 0.2}, 3.0);
  std::vector<cv::Vec3d> a, b;
  for (int i = 0; i < 200; ++i) {
    cv::Vec3d v = cv::normalize(cv::Vec3d(0.4 * n01(rng), 0.4 * n01(rng), 1.0));
    a.push_back(v);
    b.push_back(R * v);
  }
  const RotationFit fit = fit_implied_rotation(a, b);
  CHECK(cv::norm(fit.R10 - R, cv::NORM_INF) < 1e-12);
  CHECK_THROWS_AS(fit_implied_rotation({a[0], a[1]}, {b[0], b[1]}), NumericalError);
}

TEST_CASE("implied rotation is a minimum of mrcal's Huber cost", "[projection_diff]") {
  // 100 rays related by R plus 5 rays 20 deg off. mrcal's residual is the squared angle,
  // so its cost is quartic in the inliers' angle and the 5 outliers (Huber-linear) pull the
  // fit by degrees: the fit must differ from the closed form and be a local minimum.
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  const cv::Matx33d R = rotation({0, 1, 0}, 1.0);
  std::vector<cv::Vec3d> a, b;
  for (int i = 0; i < 105; ++i) {
    cv::Vec3d v = cv::normalize(cv::Vec3d(0.3 * n01(rng), 0.3 * n01(rng), 1.0));
    a.push_back(v);
    b.push_back(i < 100 ? R * v : rotation({1, 0, 0}, 20.0) * v);
  }
  const cv::Matx33d closed = closed_form_rotation(a, b);
  const RotationFit fit = fit_implied_rotation(a, b);
  const double s = kMrcalHuberScaleRad2;
  auto cost = [&](const cv::Matx33d& M) {
    double c = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const cv::Vec3d d = M * a[i] - b[i];
      const double x = d.dot(d);
      c += x <= s ? x * x : 2 * s * x - s * s;
    }
    return c;
  };
  CHECK(fit.cost == Approx(cost(fit.R10)).epsilon(1e-12));
  CHECK(fit.cost < 0.9 * cost(closed));
  for (const cv::Vec3d& axis : {cv::Vec3d(1, 0, 0), cv::Vec3d(0, 1, 0), cv::Vec3d(0, 0, 1)})
    for (double deg : {-1e-3, 1e-3}) CHECK(cost(rotation(axis, deg) * fit.R10) >= fit.cost * (1 - 1e-12));
}

TEST_CASE("a 1 percent focal change gives the analytic difference", "[projection_diff]") {
  // Pin-hole models with the principal point at the imager centre: the fitted rotation is
  // the identity by symmetry and diff(q) = 0.01 (q - c) exactly.
  const auto m0 = make_decal_projector(pinhole(500));
  const auto m1 = make_decal_projector(pinhole(505));
  const DiffGrid d = projection_diff(*m0, *m1);
  double sum2 = 0, mx = 0;
  const cv::Point2d c(319.5, 239.5);
  for (const cv::Point2d& q : d.grid.q) {
    const double e = 0.01 * cv::norm(q - c);
    sum2 += e * e;
    mx = std::max(mx, e);
  }
  const DiffStats s = diff_stats(d);
  CHECK(s.rms == Approx(std::sqrt(sum2 / d.grid.q.size())).epsilon(1e-6));
  CHECK(s.max == Approx(mx).epsilon(1e-6));
  CHECK(d.rotation_deg() < 1e-6);
}

TEST_CASE("the observed-region fit uses and measures only the masked cells", "[projection_diff]") {
  const auto m0 = make_decal_projector(pinhole(500));
  const auto m1 = make_decal_projector(pinhole(505));
  Observations obs;
  obs.width = 2;
  obs.height = 2;
  View v;
  v.name = "a";
  v.points = {{100, 100}, {300, 100}, {100, 300}, {300, 300}};
  v.weights = {1, 1, 1, 0};  // the missing corner must not count
  obs.views.push_back(v);
  const ObservedRegion region = observed_region({obs});
  REQUIRE(region.hull.size() == 3);
  CHECK(region.area_px2() == Approx(200.0 * 200.0 / 2));
  CHECK(region.contains({150, 150}));
  CHECK_FALSE(region.contains({290, 290}));
  const ImagerGrid g = sample_imager(60, std::nullopt, {640, 480});
  DiffOptions o;
  o.fit_cells = cells_inside(g, region);
  const DiffGrid d = projection_diff(*m0, *m1, o);
  int inside = 0;
  for (bool b : *o.fit_cells) inside += b;
  CHECK(d.fit_cells == inside);
  CHECK(diff_stats(d, &*o.fit_cells).cells == inside);
}

TEST_CASE("decal's projector holds rays past 90 degrees off the axis", "[projection_diff]") {
  // A Kannala-Brandt camera (OpenCV's fisheye fit of samples/fisheye-jy, f = 450; its law
  // grows up to 92 degrees): a ray 91 degrees off the axis images inside the 1280x800 imager.
  Calibration c = pinhole(450, {1280, 800});
  c.camera.distortion = make_distortion_model("kannala-brandt", {-0.00146, -0.00330, 0.00606, -0.00374},
                                       DistortionModel::Domain::Normalized);
  const auto p = make_decal_projector(c);
  const double t = 91 * CV_PI / 180;
  const cv::Vec3d ray(std::sin(t) * 0.8, std::sin(t) * 0.6, std::cos(t));
  const auto q = p->project(ray);
  REQUIRE(q);
  CHECK((q->x >= 0 && q->x <= 1279 && q->y >= 0 && q->y <= 799));
  const auto v = p->unproject(*q);
  REQUIRE(v);
  CHECK(cv::norm(*v - ray) < 1e-9);
  // The cells past 90 degrees count, and a model differs from itself by nothing.
  const DiffGrid d = projection_diff(*p, *p);
  int past_90 = 0;
  for (size_t i = 0; i < d.grid.q.size(); ++i)
    if (const auto r = p->unproject(d.grid.q[i]); r && (*r)[2] < 0 && d.diff[i]) ++past_90;
  CHECK(past_90 > 10);
  CHECK(diff_stats(d).max < 1e-6);
}

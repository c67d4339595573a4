// Kannala-Brandt with decentring and thin-prism terms: kannala-brandt exactly at zero non-radial
// terms, the non-radial step's closed form, rays past 90 degrees (round trip, Jacobians by
// central differences), and the edge of its valid domain.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/camera/kannala_brandt.h"
#include "core/camera/kannala_brandt_prism.h"
#include "ray_checks.h"

using namespace decal;

namespace {

const std::vector<double> kKb{-0.0135, 0.021, -0.0109, 0.0021};  // a real fisheye's shape (to ~105 deg)
const std::vector<double> kNonRadial{0.0012, -0.0007, 0.002, -0.0005, -0.0015, 0.0004};

std::vector<double> with(const std::vector<double>& kb, const std::vector<double>& rest) {
  std::vector<double> p = kb;
  p.insert(p.end(), rest.begin(), rest.end());
  return p;
}

KannalaBrandtPrismModel model(const std::vector<double>& p) {
  KannalaBrandtPrismModel m;
  m.set_params(p);
  return m;
}

cv::Vec3d ray(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

TEST_CASE("kannala-brandt-prism: kannala-brandt at zero non-radial terms, the step's closed form",
          "[camera][kannala-brandt-prism]") {
  KannalaBrandtModel kb;
  kb.set_params(kKb);
  const auto zero = model(with(kKb, {0, 0, 0, 0, 0, 0}));
  REQUIRE(zero.fisheye_equivalent());
  CHECK(*zero.fisheye_equivalent() == kKb);
  const auto m = model(with(kKb, kNonRadial));
  CHECK_FALSE(m.fisheye_equivalent());
  for (double t : {0.0, 0.3, 1.2, 1.75})
    for (double phi : {0.0, 0.9, 2.5, -1.7}) {
      INFO("theta " << t << " phi " << phi);
      const auto a = kb.project_ray(ray(t, phi));
      REQUIRE(a);
      CHECK(*zero.project_ray(ray(t, phi)) == *a);
      // m = (a + 2 p1 a b + p2 (r^2 + 2 a^2) + s1 r^2 + s2 r^4, b + p1 (r^2 + 2 b^2) + 2 p2 a b + s3 r^2 + s4 r^4)
      const double x = a->x, y = a->y, r2 = x * x + y * y;
      const auto& q = kNonRadial;
      const cv::Point2d want(x + 2 * q[0] * x * y + q[1] * (r2 + 2 * x * x) + q[2] * r2 + q[3] * r2 * r2,
                             y + q[0] * (r2 + 2 * y * y) + 2 * q[1] * x * y + q[4] * r2 + q[5] * r2 * r2);
      const auto got = m.project_ray(ray(t, phi));
      REQUIRE(got);
      CHECK(cv::norm(*got - want) < 1e-15);
    }
}

TEST_CASE("kannala-brandt-prism on rays: past 90 degrees, round trip and Jacobians by differences",
          "[camera][kannala-brandt-prism]") {
  const auto c = testing::check_rays("kannala-brandt-prism", with(kKb, kNonRadial), 1.8);
  CHECK(c.max_theta > 1.79);
  CHECK(c.trip < 1e-12);
  CHECK(c.plane < 1e-12);
  CHECK(c.jx < 1e-6);
  CHECK(c.jp < 1e-6);
}

TEST_CASE("kannala-brandt-prism: valid domain is kannala-brandt's where the step stays near the identity",
          "[camera][kannala-brandt-prism]") {
  // kannala-brandt's bound: theta_d = theta (1 - 0.3 theta^2) stops growing at 1 / sqrt(0.9)
  const auto folds = model(with({-0.3, 0, 0, 0}, kNonRadial));
  const double tmax = 1 / std::sqrt(0.9);
  CHECK(folds.project_ray(ray(tmax - 1e-6, 0.4)));
  CHECK_FALSE(folds.project_ray(ray(tmax + 1e-6, 0.4)));
  // a thin prism so strong the step folds: d m_x / d a = 1 + 2 s1 a + 4 s2 r^2 a falls below
  // 1/4 on the -x side at a = -0.75 / (2 s1) = -1.5 (s2 = 0), inside the equidistant law's reach
  const auto prism = model({0, 0, 0, 0, 0, 0, 0.25, 0, 0, 0});
  CHECK(prism.project_ray(ray(1.4, M_PI)));
  CHECK_FALSE(prism.project_ray(ray(1.6, M_PI)));
  CHECK(prism.project_ray(ray(2.5, 0)));  // on the +x side it stays one-to-one
  // a point past the fold is refused, never answered wrongly
  CHECK_FALSE(prism.unproject_ray({-1.2, 0}));
  const auto back = prism.unproject_ray(*prism.project_ray(ray(1.4, M_PI)));
  REQUIRE(back);
  CHECK(cv::norm(*back - ray(1.4, M_PI)) < 1e-12);
  CHECK_FALSE(prism.unproject_ray({std::nan(""), 0}));
}

// The enhanced unified camera model: its closed forms at known parameters, the unified model
// it extends (the double sphere at alpha = 0), rays past 90 degrees (round trip, Jacobians by
// differences), and the edge of its valid domain.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/camera/double_sphere.h"
#include "core/camera/eucm.h"
#include "ray_checks.h"

using namespace decal;

namespace {

EucmModel model(double alpha, double beta) {
  EucmModel m;
  m.set_params({alpha, beta});
  return m;
}

cv::Vec3d ray(double theta, double phi = 0.3) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// The last angle off the axis the projection holds: z = -w d, tan^2 = (1 - w^2) / (w^2 beta).
double top(double alpha, double beta) {
  const double w = model(alpha, beta).w();
  return M_PI - std::atan(std::sqrt((1 - w * w) / (w * w * beta)));
}

}  // namespace

TEST_CASE("eucm: known laws at special parameters", "[camera][eucm]") {
  for (double t : {0.1, 0.7, 1.4, 2.0}) {
    INFO("theta " << t);
    // default alpha = 0.5, beta = 1: |m| = 2 tan(theta / 2)
    const auto m = EucmModel().project_ray(ray(t));
    REQUIRE(m);
    CHECK(std::hypot(m->x, m->y) == Approx(2 * std::tan(t / 2)).epsilon(1e-14));
    // alpha = 0: the pin-hole, in front only
    const auto p = model(0, 1.3).project_ray(ray(t));
    CHECK(bool(p) == (t < M_PI / 2));
    if (p) CHECK(std::hypot(p->x, p->y) == Approx(std::tan(t)).epsilon(1e-14));
  }
  // beta = 1: the unified model with xi = alpha / (1 - alpha), which is the double sphere at
  // alpha = 0, scaled by 1 / (1 - alpha)
  for (double a : {0.2, 0.45}) {
    DoubleSphereModel ucm;
    ucm.set_params({a / (1 - a), 0});
    for (double t = 0.05; t < 2.5; t += 0.1) {
      INFO("alpha " << a << " theta " << t);
      // (the double sphere's domain, w2 = xi / sqrt(1 + xi^2) at alpha = 0, is the narrower)
      const auto e = model(a, 1).project_ray(ray(t)), u = ucm.project_ray(ray(t));
      REQUIRE(bool(e) >= bool(u));
      if (u) CHECK(cv::norm(*e * (1 - a) - *u) < 1e-14 * (1 + cv::norm(*u)));
    }
  }
  // near the axis m = (x, y) / z whatever alpha and beta
  const auto n = model(0.6, 1.1).distort({1e-6, -2e-6});
  REQUIRE(n);
  CHECK(n->x == Approx(1e-6).epsilon(1e-9));
  CHECK(n->y == Approx(-2e-6).epsilon(1e-9));
}

TEST_CASE("eucm on rays: past 90 degrees, round trip and Jacobians by differences", "[camera][eucm]") {
  // EuRoC's lens (basalt's test values): the domain ends near 133 degrees off the axis
  REQUIRE(top(0.6, 1.1) > 2.3);
  const auto r = decal::testing::check_rays("eucm", {0.6, 1.1}, 0.999 * top(0.6, 1.1));
  CHECK(r.trip < 1e-12);
  CHECK(r.plane < 1e-12);
  CHECK(r.jx < 1e-6);
  CHECK(r.jp < 1e-6);
  // alpha < 0.5: an unbounded image
  const auto r2 = decal::testing::check_rays("eucm", {0.4, 0.8}, 0.98 * top(0.4, 0.8));
  CHECK(r2.max_theta > 2.2);
  CHECK(r2.trip < 1e-12);
  CHECK(r2.jx < 1e-6);
  CHECK(r2.jp < 1e-6);
}

TEST_CASE("eucm: valid domain ends at z = -w d and r^2 = 1 / ((2 alpha - 1) beta)", "[camera][eucm]") {
  const auto m = model(0.6, 1.1);
  const double t = top(0.6, 1.1);
  CHECK(m.project_ray(ray(t * (1 - 1e-9))));
  CHECK_FALSE(m.project_ray(ray(t * (1 + 1e-9))));
  CHECK_FALSE(m.project_ray({0, 0, -1}));
  CHECK_FALSE(m.project_ray({0, 0, 0}));
  const double r_max = 1 / std::sqrt((2 * 0.6 - 1) * 1.1);
  const auto edge = m.unproject_ray({r_max * (1 - 1e-9), 0});
  REQUIRE(edge);
  CHECK(std::acos((*edge)[2]) == Approx(t).epsilon(1e-4));
  CHECK_FALSE(m.unproject_ray({r_max, 0}));
  // alpha = 1: the law folds back at 90 degrees
  CHECK(model(1, 1).project_ray(ray(M_PI / 2 - 1e-6)));
  CHECK_FALSE(model(1, 1).project_ray(ray(M_PI / 2 + 1e-6)));
  // X/Z: only in front
  CHECK_FALSE(m.undistort(*m.project_ray(ray(1.7))));
  CHECK(m.undistort(*m.project_ray(ray(1.5))));
  // parameters outside alpha in [0, 1], beta > 0: nothing maps
  CHECK_FALSE(model(1.01, 1).project_ray(ray(0.1)));
  CHECK_FALSE(model(0.5, 0).project_ray(ray(0.1)));
  CHECK_FALSE(model(0.5, -1).unproject_ray({0.1, 0}));
  CHECK_THROWS(model(0.5, INFINITY));
}

// The double-sphere model: its closed forms at known parameters, the simulator's own law, rays
// past 90 degrees (round trip, Jacobians by differences), and the edge of its valid domain.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/camera/double_sphere.h"
#include "core/sim/true_lens.h"
#include "ray_checks.h"

using namespace decal;

namespace {

DoubleSphereModel model(double xi, double alpha) {
  DoubleSphereModel m;
  m.set_params({xi, alpha});
  return m;
}

cv::Vec3d ray(double theta, double phi = 0.3) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

TEST_CASE("double-sphere: known laws at special parameters", "[camera][double-sphere]") {
  for (double t : {0.1, 0.7, 1.4, 2.0}) {
    INFO("theta " << t);
    // xi = 0, alpha = 0.5: |m| = 2 tan(theta / 2), past 90 degrees too
    const auto m = model(0, 0.5).project_ray(ray(t));
    REQUIRE(m);
    CHECK(std::hypot(m->x, m->y) == Approx(2 * std::tan(t / 2)).epsilon(1e-14));
    // xi = alpha = 0: the pin-hole, in front only
    const auto p = model(0, 0).project_ray(ray(t));
    CHECK(bool(p) == (t < M_PI / 2));
    if (p) CHECK(std::hypot(p->x, p->y) == Approx(std::tan(t)).epsilon(1e-14));
    // xi = 1, alpha = 0: the unified model at xi = 1, |m| = tan(theta / 2)
    const auto u = model(1, 0).project_ray(ray(t));
    REQUIRE(u);
    CHECK(std::hypot(u->x, u->y) == Approx(std::tan(t / 2)).epsilon(1e-14));
  }
  // near the axis m = (x, y) / ((1 + xi) z)
  const auto n = model(-0.2, 0.6).distort({1e-6, -2e-6});
  REQUIRE(n);
  CHECK(n->x == Approx(1e-6 / 0.8).epsilon(1e-9));
  CHECK(n->y == Approx(-2e-6 / 0.8).epsilon(1e-9));
}

TEST_CASE("double-sphere: the simulator's double-sphere lens, both directions", "[camera][double-sphere]") {
  TrueLens lens;
  lens.lens = Lens::DoubleSphere;
  lens.fx = lens.fy = 1;
  lens.xi = -0.18;
  lens.alpha = 0.59;
  const auto m = model(lens.xi, lens.alpha);
  double worst = 0;
  for (double t = 0; t < 2.0; t += 0.05) {
    const auto a = m.project_ray(ray(t, 2 * t)), b = lens.project(ray(t, 2 * t));
    REQUIRE(bool(a) == bool(b));
    if (!a) continue;
    worst = std::max(worst, cv::norm(*a - *b));
    worst = std::max(worst, cv::norm(*m.unproject_ray(*a) - *lens.unproject(*b)));
  }
  CHECK(worst < 1e-14);
}

TEST_CASE("double-sphere on rays: past 90 degrees, round trip and Jacobians by differences",
          "[camera][double-sphere]") {
  // a wide lens (basalt's test values): its domain ends near 120 degrees off the axis
  const auto m = model(-0.2, 0.6);
  const double top = std::acos(-m.w2());
  REQUIRE(top > 2.0);
  const auto r = decal::testing::check_rays("double-sphere", {-0.2, 0.6}, 0.999 * top);
  CHECK(r.trip < 1e-12);
  CHECK(r.plane < 1e-12);
  CHECK(r.jx < 1e-6);
  CHECK(r.jp < 1e-6);
  // and a law with alpha < 0.5, xi > 0 (unbounded image, domain past 140 degrees)
  const auto m2 = model(0.3, 0.4);
  const auto r2 = decal::testing::check_rays("double-sphere", {0.3, 0.4}, 0.98 * std::acos(-m2.w2()));
  CHECK(r2.max_theta > 2.4);
  CHECK(r2.trip < 1e-12);
  CHECK(r2.jx < 1e-6);
  CHECK(r2.jp < 1e-6);
}

TEST_CASE("double-sphere: valid domain ends at z = -w2 |X|, the image at that ray's projection", "[camera][double-sphere]") {
  const auto m = model(-0.2, 0.6);
  const double top = std::acos(-m.w2());
  CHECK(m.project_ray(ray(top * (1 - 1e-9))));
  CHECK_FALSE(m.project_ray(ray(top * (1 + 1e-9))));
  CHECK_FALSE(m.project_ray({0, 0, -1}));
  CHECK_FALSE(m.project_ray({0, 0, 0}));
  // the image's edge: the projection of the domain's last ray; beyond it (up to where the law
  // folds, r^2 = 1 / (2 alpha - 1), a little further out) refused
  const double r_top = cv::norm(*m.project_ray(ray(top * (1 - 1e-9))));
  const double r_max = 1 / std::sqrt(2 * 0.6 - 1);
  REQUIRE(r_top < r_max);
  const auto edge = m.unproject_ray({0, r_top * (1 - 1e-9)});
  REQUIRE(edge);
  CHECK(std::acos((*edge)[2]) == Approx(top).epsilon(1e-4));
  CHECK_FALSE(m.unproject_ray({0, r_top * (1 + 1e-6)}));
  CHECK_FALSE(m.unproject_ray({0, 0.5 * (r_top + r_max)}));
  CHECK_FALSE(m.unproject_ray({0, r_max}));
  CHECK_FALSE(m.unproject_ray({r_max, r_max}));
  // X/Z: only in front
  CHECK_FALSE(m.undistort(*m.project_ray(ray(1.7))));
  CHECK(m.undistort(*m.project_ray(ray(1.5))));
  // parameters outside xi in [-1, 1], alpha in [0, 1]: nothing maps
  CHECK_FALSE(model(-1.1, 0.6).project_ray(ray(0.1)));
  CHECK_FALSE(model(0, 1.01).project_ray(ray(0.1)));
  CHECK_FALSE(model(0, -0.01).unproject_ray({0.1, 0}));
  CHECK_THROWS(model(std::nan(""), 0.5));
}

TEST_CASE("double-sphere: at xi = 0, xi aliases with the focal length and alpha to first order",
          "[camera][double-sphere]") {
  // dm/dxi = -m + (1 - 2 alpha) dm/dalpha at xi = 0, for every ray: (f, xi, alpha) ~
  // (f (1 + e), e, alpha + (2 alpha - 1) e) projects the same to first order (why fits do not
  // start there, and why a lens whose best xi is 0 has a singular linear covariance in fx)
  const auto m = model(0, 0.64);
  double worst = 0, size = 0;
  for (double t = 0.1; t < 2.0; t += 0.1) {
    Matrix2Xd Jp;
    const auto q = m.project_ray_with_jacobians(Eigen::Vector3d(ray(t)[0], ray(t)[1], ray(t)[2]), nullptr, &Jp);
    REQUIRE(q);
    const Eigen::Vector2d alias = -Eigen::Vector2d(q->x, q->y) + (1 - 2 * 0.64) * Jp.col(1);
    worst = std::max(worst, (Jp.col(0) - alias).norm());
    size = std::max(size, Jp.col(0).norm());
  }
  CHECK(worst < 1e-14);
  CHECK(size > 0.1);
  // away from 0 it does not alias
  const auto m2 = model(-0.2, 0.64);
  Matrix2Xd Jp;
  const auto q = m2.project_ray_with_jacobians(Eigen::Vector3d(ray(1.5)[0], ray(1.5)[1], ray(1.5)[2]), nullptr, &Jp);
  REQUIRE(q);
  CHECK((Jp.col(0) - (-Eigen::Vector2d(q->x, q->y) + (1 - 2 * 0.64) * Jp.col(1))).norm() > 1e-3);
}

// Kannala-Brandt against OpenCV's own fisheye functions, and the edge of its valid domain.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/camera/kannala_brandt.h"

using namespace decal;

namespace {

KannalaBrandtModel model(const std::vector<double>& k) {
  KannalaBrandtModel m;
  m.set_params(k);
  return m;
}

// Directions up to `max_deg` off the axis, plus the axis itself and a nearly axial one.
std::vector<cv::Point3d> directions(double max_deg, int n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<cv::Point3d> P{{0, 0, 1}, {1e-9, -2e-10, 1}, {3e-8, 1e-8, 2}};
  for (int i = 0; i < n; ++i) {
    const double t = max_deg * M_PI / 180 * U(rng), phi = 2 * M_PI * U(rng), z = 0.5 + 2 * U(rng);
    P.push_back({z * std::tan(t) * std::cos(phi), z * std::tan(t) * std::sin(phi), z});
  }
  return P;
}

const std::vector<double> kJy{-0.0135, 0.021, -0.0109, 0.0021};  // a real fisheye's shape

}  // namespace

TEST_CASE("kannala-brandt: distort is cv::fisheye::projectPoints", "[camera][kannala-brandt]") {
  const auto m = model(kJy);
  const auto P = directions(88, 400);
  std::vector<cv::Point2d> cv_x;
  cv::fisheye::projectPoints(P, cv_x, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Matx33d::eye(), kJy);
  double worst = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const auto d = m.distort({P[i].x / P[i].z, P[i].y / P[i].z});
    REQUIRE(d);
    worst = std::max(worst, cv::norm(*d - cv_x[i]));
  }
  CHECK(worst < 1e-12);

  // in pixels, with skew: OpenCV's alpha = skew / fx
  const cv::Matx33d K(412.5, 0.7, 641.2, 0, 410.9, 398.4, 0, 0, 1);
  std::vector<cv::Point2d> cv_q;
  cv::fisheye::projectPoints(P, cv_q, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, kJy, K(0, 1) / K(0, 0));
  double worst_px = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const auto d = m.distort({P[i].x / P[i].z, P[i].y / P[i].z});
    const cv::Point2d q(K(0, 0) * d->x + K(0, 1) * d->y + K(0, 2), K(1, 1) * d->y + K(1, 2));
    worst_px = std::max(worst_px, cv::norm(q - cv_q[i]));
  }
  CHECK(worst_px < 1e-9);
}

TEST_CASE("kannala-brandt: undistort inverts distort and agrees with cv::fisheye::undistortPoints",
          "[camera][kannala-brandt]") {
  const auto m = model(kJy);
  const auto P = directions(85, 400);
  std::vector<cv::Point2d> xd;
  double worst_round_trip = 0;
  for (const auto& p : P) {
    const cv::Point2d x(p.x / p.z, p.y / p.z);
    xd.push_back(*m.distort(x));
    const auto back = m.undistort(xd.back());
    REQUIRE(back);
    // relative to the radius: tan(theta) grows fast towards 90 degrees
    worst_round_trip = std::max(worst_round_trip, cv::norm(*back - x) / std::max(1.0, cv::norm(x)));
  }
  CHECK(worst_round_trip < 1e-13);
  // OpenCV iterates a fixed 10 times (to 1e-8): agreement is within its tolerance, below 70 degrees
  std::vector<cv::Point2d> cv_u;
  cv::fisheye::undistortPoints(xd, cv_u, cv::Matx33d::eye(), kJy);
  double worst = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const cv::Point2d x(P[i].x / P[i].z, P[i].y / P[i].z);
    if (std::atan(cv::norm(x)) > 70 * M_PI / 180) continue;
    worst = std::max(worst, cv::norm(*m.undistort(xd[i]) - cv_u[i]));
  }
  CHECK(worst < 1e-7);
}

TEST_CASE("kannala-brandt: valid domain ends where theta_d stops increasing, or at 180 degrees",
          "[camera][kannala-brandt]") {
  // theta_d = theta (1 - 0.3 theta^2): dtheta_d/dtheta = 1 - 0.9 theta^2 = 0 at theta = 1/sqrt(0.9)
  const auto m = model({-0.3, 0, 0, 0});
  const double tmax = 1 / std::sqrt(0.9);
  CHECK(std::abs(m.theta_max() - tmax) < 1e-12);
  const auto at = [](double theta) { return cv::Point2d(std::tan(theta) * 0.6, std::tan(theta) * 0.8); };
  REQUIRE(m.distort(at(tmax - 1e-6)));
  CHECK_FALSE(m.distort(at(tmax + 1e-6)));
  const double rho_max = m.theta_d(tmax);
  const auto u = m.undistort({rho_max * (1 - 1e-9), 0});
  REQUIRE(u);
  CHECK(std::abs(m.distort(*u)->x - rho_max * (1 - 1e-9)) < 1e-14);
  CHECK(std::atan(u->x) < tmax);
  CHECK_FALSE(m.undistort({rho_max * (1 + 1e-9), 0}));
  CHECK_FALSE(m.undistort({0, 2.0}));
  CHECK_FALSE(m.unproject_ray({0, rho_max * (1 + 1e-9)}));

  // equidistant (k = 0): theta_d = theta up to 180 degrees on rays; X/Z holds below 90 only
  const auto e = model({0, 0, 0, 0});
  CHECK(e.theta_max() == Approx(M_PI).epsilon(1e-15));
  const auto far = e.undistort({0, 1.5});
  REQUIRE(far);
  CHECK(far->y == Approx(std::tan(1.5)).epsilon(1e-13));
  CHECK_FALSE(e.undistort({M_PI / 2, 0}));
  CHECK_FALSE(e.undistort({0, 3.0}));
  CHECK(*e.undistort({0, 0}) == cv::Point2d(0, 0));
  const auto behind = e.unproject_ray({0, 3.0});  // 3 rad = 171.9 degrees off the axis
  REQUIRE(behind);
  CHECK((*behind)[2] == Approx(std::cos(3.0)).epsilon(1e-13));
  CHECK((*behind)[1] == Approx(std::sin(3.0)).epsilon(1e-13));
  CHECK_FALSE(e.unproject_ray({0, M_PI}));
  CHECK_FALSE(e.project_ray({0, 0, -1}));  // the axis behind: no direction in the image
}

TEST_CASE("kannala-brandt on rays: past 90 degrees, round trip and Jacobians by differences",
          "[camera][kannala-brandt]") {
  const auto m = model(kJy);  // increasing up to theta_max, beyond 90 degrees
  REQUIRE(m.theta_max() > 1.8);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  double worst_trip = 0, worst_jx = 0, worst_jp = 0, worst_plane = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = (i == 0 ? 0.0 : 1.8 * U(rng)), phi = 2 * M_PI * U(rng), len = 0.5 + 3 * U(rng);
    const Eigen::Vector3d X = len * Eigen::Vector3d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
    Eigen::Matrix<double, 2, 3> Jx;
    Matrix2Xd Jp;
    const auto q = m.project_ray_with_jacobians(X, &Jx, &Jp);
    REQUIRE(q);
    const auto back = m.unproject_ray(*q);
    REQUIRE(back);
    worst_trip = std::max(worst_trip, cv::norm(*back - cv::normalize(cv::Vec3d(X[0], X[1], X[2]))));
    // below 90 degrees the ray form is the X/Z form
    if (X[2] > 0) {
      const auto d = m.distort({X[0] / X[2], X[1] / X[2]});
      REQUIRE(d);
      worst_plane = std::max(worst_plane, cv::norm(*d - *q));
    }
    if (i == 0) continue;  // the axis: the X/Z branch, its Jacobians are distort's
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6 * len;
      Eigen::Vector3d a = X, b = X;
      a[k] += h;
      b[k] -= h;
      const cv::Point2d d = (*m.project_ray_with_jacobians(a, nullptr, nullptr) - *m.project_ray_with_jacobians(b, nullptr, nullptr)) / (2 * h);
      worst_jx = std::max(worst_jx, std::hypot(d.x - Jx(0, k), d.y - Jx(1, k)));
    }
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-7;
      auto pa = kJy, pb = kJy;
      pa[k] += h;
      pb[k] -= h;
      const cv::Point2d d = (*model(pa).project_ray_with_jacobians(X, nullptr, nullptr) -
                             *model(pb).project_ray_with_jacobians(X, nullptr, nullptr)) / (2 * h);
      worst_jp = std::max(worst_jp, std::hypot(d.x - Jp(0, k), d.y - Jp(1, k)));
    }
  }
  CHECK(worst_trip < 1e-12);
  CHECK(worst_plane < 1e-12);
  CHECK(worst_jx < 1e-6);
  CHECK(worst_jp < 1e-6);
}

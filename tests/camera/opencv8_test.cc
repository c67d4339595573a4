// opencv8: distort equals cv::projectPoints, Jacobians vs central differences, the
// iterative inverse round-trips and refuses what it cannot invert.
#include <catch2/catch.hpp>

#include <random>

#include <opencv2/calib3d.hpp>

#include "core/camera/opencv8.h"

using namespace decal;

namespace {
const std::vector<double> kCoeffs = {-0.28, 0.09, 0.0012, -0.0007, -0.012, 0.05, 0.01, 0.002};
}

TEST_CASE("opencv8 distort equals cv::projectPoints", "[zhang]") {
  OpenCV8Model m;
  m.set_params(kCoeffs);
  std::vector<cv::Point3d> X;
  for (double x = -0.7; x <= 0.7; x += 0.1)
    for (double y = -0.5; y <= 0.5; y += 0.1) X.emplace_back(x, y, 1.0);
  std::vector<cv::Point2d> q;
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Matx33d::eye(), kCoeffs, q);
  for (size_t i = 0; i < X.size(); ++i) {
    const auto d = m.distort({X[i].x, X[i].y});
    REQUIRE(d);
    CHECK(d->x == Approx(q[i].x).margin(1e-14));
    CHECK(d->y == Approx(q[i].y).margin(1e-14));
  }
}

TEST_CASE("opencv8 analytic Jacobians match central differences", "[zhang]") {
  OpenCV8Model m;
  m.set_params(kCoeffs);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.6, 0.6);
  for (int t = 0; t < 30; ++t) {
    const cv::Point2d x(U(rng), U(rng) * 0.8);
    Eigen::Matrix2d Jx;
    Matrix2Xd Jk;
    REQUIRE(m.distort_with_jacobians(x, &Jx, &Jk, nullptr));
    const double h = 1e-6;
    for (int c = 0; c < 2; ++c) {
      const cv::Point2d dx(c == 0 ? h : 0, c == 1 ? h : 0);
      const cv::Point2d num = (*m.distort(x + dx) - *m.distort(x - dx)) / (2 * h);
      CHECK(Jx(0, c) == Approx(num.x).margin(1e-8));
      CHECK(Jx(1, c) == Approx(num.y).margin(1e-8));
    }
    for (int k = 0; k < 8; ++k) {
      auto kp = kCoeffs, km = kCoeffs;
      kp[k] += h;
      km[k] -= h;
      OpenCV8Model a, b;
      a.set_params(kp);
      b.set_params(km);
      const cv::Point2d num = (*a.distort(x) - *b.distort(x)) / (2 * h);
      CHECK(Jk(0, k) == Approx(num.x).margin(1e-8));
      CHECK(Jk(1, k) == Approx(num.y).margin(1e-8));
    }
  }
}

TEST_CASE("opencv8 iterative undistort round-trips and agrees with cv::undistortPoints", "[zhang]") {
  OpenCV8Model m;
  m.set_params(kCoeffs);
  std::vector<cv::Point2d> xd;
  std::vector<cv::Point2d> ideal;
  for (double x = -0.6; x <= 0.6; x += 0.05)
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      ideal.emplace_back(x, y);
      xd.push_back(*m.distort({x, y}));
    }
  std::vector<cv::Point2d> cvu;
  cv::undistortPoints(xd, cvu, cv::Matx33d::eye(), kCoeffs, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  for (size_t i = 0; i < xd.size(); ++i) {
    const auto u = m.undistort(xd[i]);
    REQUIRE(u);
    CHECK(std::abs(u->x - ideal[i].x) < 1e-12);
    CHECK(std::abs(u->y - ideal[i].y) < 1e-12);
    CHECK(std::abs(u->x - cvu[i].x) < 1e-9);
    CHECK(std::abs(u->y - cvu[i].y) < 1e-9);
  }
  // Beyond the fold of the radial map (here ~ r = 1.1 for k1 = -0.28 alone) there is no
  // inverse: nullopt, never a sentinel.
  OpenCV8Model strong;
  strong.set_params({-0.28, 0, 0, 0, 0, 0, 0, 0});
  CHECK_FALSE(strong.undistort({0.9, 0.0}));
  CHECK(strong.undistort({0.3, 0.0}));
  OpenCV8Model pole;
  pole.set_params({0, 0, 0, 0, 0, -1.0, 0, 0});  // denominator 1 - r2 vanishes at r = 1
  CHECK_FALSE(pole.distort({1.2, 0.0}));
}

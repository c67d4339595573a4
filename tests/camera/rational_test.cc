#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/camera/rational.h"
#include "support/differences.h"
#include "support/example_models.h"

using namespace decal;
using decal::testing::central_difference;
using decal::testing::example_rational;
using decal::testing::image_grid;

namespace {

constexpr double kRoundTripPx = 1e-9;

}  // namespace

TEST_CASE("rational model round trip on the image grid incl centre and edges", "[decoupled]") {
  const RationalModel m = example_rational();
  REQUIRE(m.valid_radius() > 500.0);  // covers the whole 640x480 image about (300, 260)
  auto grid = image_grid(640, 480, 20);
  grid.push_back(m.centre());
  double worst = 0;
  for (const auto& q : grid) {
    auto qo = m.undistort(q);
    REQUIRE(qo);
    auto back = m.distort(*qo);
    REQUIRE(back);
    worst = std::max(worst, std::hypot(back->x - q.x, back->y - q.y));
    // and the other way round, from an ideal point
    auto qd = m.distort(q);
    if (qd) {
      auto qo2 = m.undistort(*qd);
      REQUIRE(qo2);
      worst = std::max(worst, std::hypot(qo2->x - q.x, qo2->y - q.y));
    }
  }
  CHECK(worst < kRoundTripPx);
  // identity A: the map is the identity
  RationalModel id;
  id.set_centre({100, 50});
  auto q = id.undistort({412.5, 33.25});
  REQUIRE(q);
  CHECK(q->x == Approx(412.5).epsilon(1e-15));
  CHECK(q->y == Approx(33.25).epsilon(1e-15));
}

TEST_CASE("rational model refuses points outside its valid disc", "[decoupled]") {
  RationalModel m;
  RationalModel::MatrixA A = m.A();
  A(2, 0) = A(2, 2) = -2.0;  // n3 = 1 - 2 |x|^2 vanishes at |x| = 0.707 L
  m.set_A(A);
  m.set_centre({0, 0});
  // along a ray the radial derivative of r / (1 - 2 r^2 / L^2)... is positive until n3 = 0;
  // the valid radius must be below 707 px and the model must refuse points beyond it
  CHECK(m.valid_radius() < 707.2);
  CHECK(m.valid_radius() > 600.0);
  CHECK_FALSE(m.undistort({m.valid_radius() + 1.0, 0.0}));
  CHECK(m.undistort({m.valid_radius() - 1.0, 0.0}));
}

TEST_CASE("rational Jacobians match central differences", "[decoupled]") {
  const RationalModel m = example_rational();
  const cv::Point2d q(512.3, 97.8);
  Eigen::Matrix2d Jq, Jc;
  Matrix2Xd Jp;
  REQUIRE(m.undistort_with_jacobians(q, &Jq, &Jp, &Jc));
  auto f_q = [&](const Eigen::VectorXd& x) {
    auto o = *m.undistort({x[0], x[1]});
    return Eigen::Vector2d(o.x, o.y);
  };
  const Eigen::MatrixXd nq = central_difference(f_q, Eigen::Vector2d(q.x, q.y), 2, 1e-3);
  CHECK((nq - Jq).norm() < 1e-7 * Jq.norm());
  auto f_p = [&](const Eigen::VectorXd& x) {
    RationalModel mm = m;
    mm.set_params(std::vector<double>(x.data(), x.data() + 18));
    auto o = *mm.undistort(q);
    return Eigen::Vector2d(o.x, o.y);
  };
  const auto p = m.params();
  const Eigen::MatrixXd np = central_difference(f_p, Eigen::Map<const Eigen::VectorXd>(p.data(), 18), 2, 1e-6);
  CHECK((np - Jp).norm() < 1e-6 * Jp.norm());
  auto f_c = [&](const Eigen::VectorXd& x) {
    RationalModel mm = m;
    mm.set_centre({x[0], x[1]});
    auto o = *mm.undistort(q);
    return Eigen::Vector2d(o.x, o.y);
  };
  const Eigen::MatrixXd nc = central_difference(f_c, Eigen::Vector2d(m.centre().x, m.centre().y), 2, 1e-3);
  CHECK((nc - Jc).norm() < 1e-6 * std::max(1.0, Jc.norm()));
  // distort (Newton + implicit function theorem)
  Eigen::Matrix2d Dq;
  Matrix2Xd Dp;
  REQUIRE(m.distort_with_jacobians(q, &Dq, &Dp, nullptr));
  auto g_q = [&](const Eigen::VectorXd& x) {
    auto o = *m.distort({x[0], x[1]});
    return Eigen::Vector2d(o.x, o.y);
  };
  const Eigen::MatrixXd ndq = central_difference(g_q, Eigen::Vector2d(q.x, q.y), 2, 1e-3);
  CHECK((ndq - Dq).norm() < 1e-6 * Dq.norm());
  auto g_p = [&](const Eigen::VectorXd& x) {
    RationalModel mm = m;
    mm.set_params(std::vector<double>(x.data(), x.data() + 18));
    auto o = *mm.distort(q);
    return Eigen::Vector2d(o.x, o.y);
  };
  const Eigen::MatrixXd ndp = central_difference(g_p, Eigen::Map<const Eigen::VectorXd>(p.data(), 18), 2, 1e-6);
  CHECK((ndp - Dp).norm() < 1e-5 * Dp.norm());
}

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/camera/division.h"
#include "support/differences.h"

using namespace decal;
using decal::testing::central_difference;
using decal::testing::image_grid;

namespace {

constexpr double kRoundTripPx = 1e-9;

}  // namespace

TEST_CASE("division model: stereographic exactness, round trip, Jacobians, valid disc", "[decoupled]") {
  // A stereographic lens about c seen as a pin-hole: r_u = r_d / (1 - r_d^2 / 4 f^2),
  // i.e. lambda1 = -L^2 / (4 f^2) with L = 1000 px.
  const double f = 250.0;
  DivisionModel m(2);
  m.set_params({-1e6 / (4 * f * f), 0.0});
  m.set_centre({315, 267});
  for (double theta_deg : {0.0, 10.0, 40.0, 70.0}) {
    const double th = theta_deg * M_PI / 180;
    const double rd = 2 * f * std::tan(th / 2), ru = f * std::tan(th);
    auto qo = m.undistort({315 + rd * 0.6, 267 - rd * 0.8});
    REQUIRE(qo);
    CHECK(std::hypot(qo->x - 315, qo->y - 267) == Approx(ru).margin(1e-9));
  }
  // valid disc: D = 1 - r^2/(4f^2) > 0 and D - 2 s D' = 1 + r^2/(4 f^2) > 0 -> r < 2f
  CHECK(m.valid_radius() == Approx(2 * f).epsilon(1e-9));
  CHECK_FALSE(m.undistort({315 + 2 * f + 1, 267}));
  double worst = 0;
  for (const auto& q : image_grid(640, 480, 16)) {
    if (std::hypot(q.x - 315, q.y - 267) >= 0.99 * 2 * f) continue;
    auto qo = m.undistort(q);
    REQUIRE(qo);
    auto back = m.distort(*qo);
    REQUIRE(back);
    worst = std::max(worst, std::hypot(back->x - q.x, back->y - q.y));
  }
  CHECK(worst < kRoundTripPx);
  // Jacobians of undistort and distort, two coefficients in use
  DivisionModel m2(2);
  m2.set_params({-0.8, 0.3});
  m2.set_centre({300, 250});
  const cv::Point2d q(470.5, 95.25);
  Eigen::Matrix2d Jq, Jc;
  Matrix2Xd Jp;
  REQUIRE(m2.undistort_with_jacobians(q, &Jq, &Jp, &Jc));
  auto f_all = [&](const Eigen::VectorXd& x) {
    DivisionModel mm(2);
    mm.set_params({x[2], x[3]});
    mm.set_centre({x[4], x[5]});
    auto o = *mm.undistort({x[0], x[1]});
    return Eigen::Vector2d(o.x, o.y);
  };
  Eigen::VectorXd x0(6);
  x0 << q.x, q.y, -0.8, 0.3, 300, 250;
  Eigen::VectorXd h(6);
  const Eigen::MatrixXd num = central_difference(f_all, x0, 2, 1e-5);
  Eigen::MatrixXd ana(2, 6);
  ana << Jq, Jp, Jc;
  CHECK((num - ana).norm() < 1e-6 * ana.norm());
  Eigen::Matrix2d Dq, Dc;
  Matrix2Xd Dp;
  const cv::Point2d qi = *m2.undistort(q);
  REQUIRE(m2.distort_with_jacobians(qi, &Dq, &Dp, &Dc));
  auto g_all = [&](const Eigen::VectorXd& x) {
    DivisionModel mm(2);
    mm.set_params({x[2], x[3]});
    mm.set_centre({x[4], x[5]});
    auto o = *mm.distort({x[0], x[1]});
    return Eigen::Vector2d(o.x, o.y);
  };
  x0.head(2) << qi.x, qi.y;
  const Eigen::MatrixXd numd = central_difference(g_all, x0, 2, 1e-5);
  Eigen::MatrixXd anad(2, 6);
  anad << Dq, Dp, Dc;
  CHECK((numd - anad).norm() < 1e-6 * anad.norm());
}

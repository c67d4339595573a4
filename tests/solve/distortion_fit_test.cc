#include <catch2/catch.hpp>

#include <cmath>

#include "core/camera/division.h"
#include "core/camera/rational.h"
#include "core/error.h"
#include "core/solve/distortion_fit.h"
#include "support/differences.h"
#include "support/example_models.h"

using namespace decal;
using decal::testing::example_rational;
using decal::testing::image_grid;

TEST_CASE("rational closed form recovers a known A exactly from noise-free pairs", "[decoupled]") {
  const RationalModel truth = example_rational();
  std::vector<cv::Point2d> qd, qo;
  for (const auto& q : image_grid(640, 480, 40)) {
    qd.push_back(q);
    qo.push_back(*truth.undistort(q));
  }
  const RationalModel::MatrixA A = rational_closed_form(qd, qo, truth.centre());
  CHECK((A - truth.A()).cwiseAbs().maxCoeff() < 1e-9);
  // and the full fit (closed form + LM eq. 35 + distorted side) keeps it
  auto fit = fit_distortion(truth, qd, qo, {640, 480});
  CHECK(fit.rms_px < 1e-8);
  CHECK(fit.warning.empty());
  // a different centre is a gauge: the same map is found, with different A
  RationalModel other = truth;
  other.set_centre({330, 230});
  auto fit2 = fit_distortion(other, qd, qo, {640, 480});
  CHECK(fit2.rms_px < 1e-8);
}

TEST_CASE("rational fit refuses a map that folds inside the observed region", "[decoupled]") {
  // q_o = c + d / (1 + 4 |d|^2 / L^2) is a rational map (a31 = a33 = 4) whose radius
  // r / (1 + 4 r^2 / L^2) peaks at r = L / 2 = 500 px and folds back beyond: pairs observed
  // out to 600 px must be refused, pairs within 450 px accepted.
  DivisionModel fold(1);
  fold.set_params({4.0});
  fold.set_centre({0, 0});
  auto pairs = [&](double rmax, std::vector<cv::Point2d>& qd, std::vector<cv::Point2d>& qo) {
    qd.clear();
    qo.clear();
    for (double r = 10; r <= rmax; r += 10)
      for (int k = 0; k < 12; ++k) {
        const cv::Point2d d(r * std::cos(k * M_PI / 6 + 0.1), r * std::sin(k * M_PI / 6 + 0.1));
        const double D = 1 + 4 * d.dot(d) / 1e6;
        qd.push_back(d);
        qo.push_back(d / D);
      }
  };
  RationalModel start;
  start.set_centre({0, 0});
  std::vector<cv::Point2d> qd, qo;
  pairs(600, qd, qo);
  CHECK_THROWS_AS(fit_distortion(start, qd, qo, {1200, 1200}), NumericalError);
  pairs(450, qd, qo);
  const auto fit = fit_distortion(start, qd, qo, {900, 900});
  CHECK(fit.rms_px < 1e-6);
  CHECK_FALSE(fit.warning.empty());  // image corners up to 1271 px from c lie beyond the fold
}

#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibrate/coverage.h"

using namespace decal;

namespace {

// A 100 x 100 imager seeing a 2 x 2 board (points (0,0) (1,0) (0,1) (1,1)) 10 units ahead.
struct OneView {
  Board board = make_uniform_board(2, 2, 1.0, "mm");
  Calibration cal;
  Observations obs;
  View v;
  OneView() {
    cal.camera.image_width = 100;
    cal.camera.image_height = 100;
    cal.poses = {Pose{{0, 0, 0}, {0, 0, 10}}};
    obs.width = obs.height = 2;
    v.name = "a";
    v.weights = {1, 1, 1, 1};
  }
};

}  // namespace

TEST_CASE("imager coverage counts the 10x10 cells with a used corner; incidence from the poses", "[coverage]") {
  OneView one;
  auto& [board, cal, obs, v] = one;
  // cells (0,0), (9,9), (5,0) and (1,5); pixel 9.4 is still cell 0, 9.6 cell 1
  v.points = {{0, 0}, {99, 99}, {55, 9.4}, {9.6, 55}};
  obs.views = {v};
  fill_coverage(cal, board, obs);
  REQUIRE(cal.imager_coverage);
  CHECK(*cal.imager_coverage == Approx(0.04));
  REQUIRE(cal.incidence_range_deg);
  CHECK((*cal.incidence_range_deg)[0] == Approx(0.0).margin(1e-12));
  CHECK((*cal.incidence_range_deg)[1] == Approx(std::atan(std::sqrt(2.0) / 10) * 180 / M_PI));

  // Only the corners the fit used count: the last one left out.
  cal.used_weights = {{1, 1, 1, 0}};
  fill_coverage(cal, board, obs);
  CHECK(*cal.imager_coverage == Approx(0.03));
  CHECK((*cal.incidence_range_deg)[1] == Approx(std::atan(1.0 / 10) * 180 / M_PI));
}

TEST_CASE("imager coverage: a cell's edge lies between pixels 9 and 10 of a 100-pixel side", "[coverage]") {
  // Pixel centres are integers, so pixel x covers [x - 0.5, x + 0.5): the first of 10 cells of
  // 100 pixels is [-0.5, 9.5). A corner just left of that edge shares cell 0 with (0, 0); one
  // just right of it opens cell 1.
  OneView one;
  auto& [board, cal, obs, v] = one;
  constexpr double kJustInside = 9.49, kJustOutside = 9.51;
  for (const auto& [x, cells] : {std::pair{kJustInside, 1}, std::pair{kJustOutside, 2}}) {
    v.points = {{0, 0}, {x, 0}, {0, 0}, {0, 0}};
    obs.views = {v};
    fill_coverage(cal, board, obs);
    REQUIRE(cal.imager_coverage);
    CHECK(*cal.imager_coverage == Approx(cells / 100.0));
    // The same edge across the rows.
    v.points = {{0, 0}, {0, x}, {0, 0}, {0, 0}};
    obs.views = {v};
    fill_coverage(cal, board, obs);
    CHECK(*cal.imager_coverage == Approx(cells / 100.0));
  }
}

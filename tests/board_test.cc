#include <catch2/catch.hpp>

#include "core/board.h"
#include "core/error.h"

using namespace decal;

TEST_CASE("uniform board geometry and its line families", "[board]") {
  const Board b = make_uniform_board(4, 3, 2.0, "mm");
  REQUIRE(b.size() == 12);
  CHECK(b.points[b.index(2, 3)] == cv::Point3d(6.0, 4.0, 0.0));
  CHECK(b.rows().size() == 3);
  CHECK(b.columns().size() == 4);
  // diagonals of >= 3 points on a 4x3 grid: two each way
  CHECK(b.diagonals().size() == 2);
  CHECK(b.antidiagonals().size() == 2);
  CHECK(b.antidiagonals()[0] == std::vector<int>{2, 5, 8});
}

TEST_CASE("length units in metres", "[board]") {
  CHECK(metres_per_unit("in") == Approx(0.0254));
  CHECK(metres_per_unit("cm") == Approx(0.01));
  CHECK_THROWS_AS(metres_per_unit("furlong"), InputError);
}

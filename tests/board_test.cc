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

TEST_CASE("length and board-size parsing", "[board]") {
  CHECK(parse_length("19.8mm").first == Approx(19.8));
  CHECK(parse_length("2.5cm").second == "cm");
  CHECK(parse_length("0.025m").second == "m");
  CHECK(parse_length("1in").second == "in");
  CHECK(metres_per_unit("in") == Approx(0.0254));
  CHECK_THROWS_AS(parse_length("19.8"), InputError);
  CHECK_THROWS_AS(parse_length("-1mm"), InputError);
  CHECK_THROWS_AS(parse_length("abcmm"), InputError);
  CHECK_THROWS_AS(parse_length("nanmm"), InputError);
  CHECK(parse_board_size("11x15") == std::make_pair(11, 15));
  CHECK_THROWS_AS(parse_board_size("11"), InputError);
  CHECK_THROWS_AS(parse_board_size("1x15"), InputError);
  CHECK_THROWS_AS(parse_board_size("11x-3"), InputError);
  CHECK_THROWS_AS(parse_board_size("11.5x3"), InputError);
}

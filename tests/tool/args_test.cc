// The argument parser's board-size and length texts (--board WxH, --spacing 19.8mm).
#include <catch2/catch.hpp>

#include "core/error.h"
#include "tool/args.h"

using namespace decal;
using namespace decal::tool;

TEST_CASE("length and board-size parsing", "[args]") {
  CHECK(parse_length("19.8mm").first == Approx(19.8));
  CHECK(parse_length("2.5cm").second == "cm");
  CHECK(parse_length("0.025m").second == "m");
  CHECK(parse_length("1in").second == "in");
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

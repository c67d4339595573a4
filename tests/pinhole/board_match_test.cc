// refuse_board_mismatch: real fisheye views of the right board pass, the same corners read
// with another board shape or out of board order are refused naming the view.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "core/error.h"
#include "core/io/corners_io.h"
#include "core/pinhole/board_match.h"

using namespace decal;

TEST_CASE("the board check passes real fisheye views and refuses another board or shuffled corners", "[board]") {
  const std::string path = std::string(DECAL_SOURCE_DIR) + "/samples/fisheye-jy/corners.vnl";
  const Observations obs = read_corners_vnl(path, 8, 6);
  CHECK_NOTHROW(refuse_board_mismatch(make_uniform_board(8, 6, 24.4, "mm"), obs));
  // the same 48 corners per view as a 6x8 or 16x3 board
  for (const auto& [w, h] : {std::pair<int, int>{6, 8}, {16, 3}, {12, 4}}) {
    Observations other = obs;
    other.width = w;
    other.height = h;
    CHECK_THROWS_WITH(refuse_board_mismatch(make_uniform_board(w, h, 24.4, "mm"), other),
                      Catch::StartsWith("image 'stereo_pair_000.jpg': the corners do not match the " + std::to_string(w) +
                                        "x" + std::to_string(h) + " board"));
  }
  Observations shuffled = obs;
  std::mt19937 rng(5);
  std::shuffle(shuffled.views[3].points.begin(), shuffled.views[3].points.end(), rng);
  CHECK_THROWS_WITH(refuse_board_mismatch(make_uniform_board(8, 6, 24.4, "mm"), shuffled),
                    Catch::StartsWith("image '" + obs.views[3].name + "': the corners do not match"));
}

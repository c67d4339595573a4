#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/aruco/charuco.hpp>

#include "core/error.h"
#include "core/imaging/charuco.h"
#include "core/imaging/detect.h"
#include "support/charuco_render.h"

using namespace decal;

namespace {

Board test_board(const std::string& dictionary = "DICT_4X4_50") {
  return make_charuco_board(10, 8, 30.0, 22.0, "mm", dictionary);
}

// Largest distance of the detected corners from the truth; counts found and truly inside.
struct Match {
  double max_err = 0;
  int found = 0, inside = 0, found_outside = 0;
};
Match compare(const View& v, const std::vector<cv::Point2d>& truth, const std::vector<bool>& inside) {
  Match m;
  for (size_t i = 0; i < truth.size(); ++i) {
    m.inside += inside[i];
    if (!v.present(static_cast<int>(i))) continue;
    ++m.found;
    if (!inside[i]) ++m.found_outside;
    m.max_err = std::max(m.max_err, cv::norm(v.points[i] - truth[i]));
  }
  return m;
}

}  // namespace

TEST_CASE("ChArUco board: inner corners in OpenCV's id order and frame", "[charuco]") {
  const Board b = test_board();
  REQUIRE(b.width == 9);
  REQUIRE(b.height == 7);
  REQUIRE(b.charuco);
  auto cv_board = cv::aruco::CharucoBoard::create(10, 8, 30.f, 22.f,
                                                  cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
  REQUIRE(static_cast<int>(cv_board->chessboardCorners.size()) == b.size());
  for (int i = 0; i < b.size(); ++i) {  // OpenCV's corner id i = decal's point i, one square further
    CHECK(cv_board->chessboardCorners[i].x - 30.0 == Approx(b.points[i].x).margin(1e-4));
    CHECK(cv_board->chessboardCorners[i].y - 30.0 == Approx(b.points[i].y).margin(1e-4));
  }
  CHECK_NOTHROW(check_charuco_board(b));
  CHECK_THROWS_AS(check_charuco_board(test_board("DICT_9X9_1")), InputError);
  // 12 x 10 squares hold 60 markers; DICT_4X4_50 has 50.
  CHECK_THROWS_AS(check_charuco_board(make_charuco_board(12, 10, 30, 22, "mm", "DICT_4X4_50")), InputError);
  CHECK_THROWS_AS(make_charuco_board(10, 8, 30, 30, "mm", "DICT_4X4_50"), InputError);
  CHECK_THROWS_AS(make_charuco_board(2, 8, 30, 20, "mm", "DICT_4X4_50"), InputError);
}

TEST_CASE("ChArUco detection: the right corners at the right places", "[charuco]") {
  const Board board = test_board();
  const testing::CharucoCamera camera;
  const testing::CharucoRenderer renderer(board, camera);
  const auto poses = testing::charuco_poses(board);

  SECTION("whole view: every corner, within 0.3 px") {
    std::vector<bool> inside;
    const auto truth = renderer.corners(poses[1], &inside);
    const View v = detect_charuco(renderer.render(poses[1]), board);
    const Match m = compare(v, truth, inside);
    CHECK(m.inside == board.size());
    CHECK(m.found == board.size());
    CHECK(m.max_err < 0.3);
    CHECK(charuco_view_usable(v, board));
  }
  SECTION("partial view: the corners outside the frame are missing") {
    std::vector<bool> inside;
    const auto truth = renderer.corners(poses[9], &inside);
    const View v = detect_charuco(renderer.render(poses[9]), board);
    const Match m = compare(v, truth, inside);
    REQUIRE(m.inside < board.size() - 10);  // the pose does reach out of the frame
    CHECK(m.found_outside == 0);
    CHECK(m.found < board.size());
    CHECK(m.found >= m.inside * 2 / 3);  // corners near the edge may lose a marker
    CHECK(m.max_err < 0.3);
    CHECK(charuco_view_usable(v, board));
  }
  SECTION("another dictionary finds nothing") {
    const View v = detect_charuco(renderer.render(poses[0]), test_board("DICT_6X6_250"));
    CHECK(v.count_present() == 0);
    CHECK_FALSE(charuco_view_usable(v, board));
  }
}

TEST_CASE("charuco_view_usable: 8 corners over 2 rows and 2 columns", "[charuco]") {
  const Board board = test_board();
  View v;
  v.points.assign(board.size(), cv::Point2d(1, 1));
  v.weights.assign(board.size(), 0.0);
  for (int c = 0; c < 9; ++c) v.weights[c] = 1;  // one row of 9
  CHECK_FALSE(charuco_view_usable(v, board));
  v.weights[8] = 0;
  v.weights[board.width] = 1;  // 8 over two rows
  CHECK(charuco_view_usable(v, board));
  v.weights[board.width] = 0;
  CHECK_FALSE(charuco_view_usable(v, board));
}

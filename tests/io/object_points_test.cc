// Object-points files (--object-points): malformed lines name their line; Zhang's
// non-uniform 16x16 board reads with its exact coordinates.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "core/board.h"
#include "core/io/object_points.h"
#include "core/error.h"

using namespace decal;

namespace {

std::string write_tmp(const std::string& text) {
  const std::string path = "/tmp/decal_objpts_test_" + std::to_string(::getpid()) + ".txt";
  std::ofstream(path) << text;
  return path;
}

// 2x2 board: lines 1 comment, 2-5 points.
const std::string kGood = "# X Y\n0 0\n1 0\n0 1\n1 1\n";

}  // namespace

TEST_CASE("object-points files: a good file and its variants", "[objpoints]") {
  for (const std::string& text : {kGood, std::string("# X Y Z\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"),
                                  std::string("# X Y\r\n0 0\r\n1 0\r\n\r\n0 1\r\n1 1\r\n"),
                                  "\xEF\xBB\xBF" + kGood,                      // UTF-8 BOM before a comment
                                  std::string("\xEF\xBB\xBF") + "0 0\n1 0\n0 1\n1 1\n"}) {  // and before a point
    const std::string path = write_tmp(text);
    const Board b = read_object_points(path, 2, 2, "cm");
    std::remove(path.c_str());
    REQUIRE(b.points.size() == 4u);
    CHECK(b.points[3] == cv::Point3d(1, 1, 0));
    CHECK(b.unit == "cm");
    CHECK(b.spacing == 0.0);
  }
}

TEST_CASE("object-points files: malformed lines give FILE:LINE", "[objpoints]") {
  struct Case {
    const char* what;
    std::string text;
    int line;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"one column", "# X Y\n0 0\n1\n0 1\n1 1\n", 3, "got 1 columns"},
      {"four columns", "# X Y\n0 0\n1 0 0 0\n0 1\n1 1\n", 3, "got 4 columns"},
      {"not a number", "# X Y\n0 0\n1 zero\n0 1\n1 1\n", 3, "'zero' is not a finite number"},
      {"nan", "# X Y\n0 0\n1 0\nnan 1\n1 1\n", 4, "'nan' is not a finite number"},
      {"inf", "# X Y\n0 0\n1 0\n0 1\n1 inf\n", 5, "'inf' is not a finite number"},
      {"non-zero Z", "# X Y\n0 0\n1 0 0.5\n0 1\n1 1\n", 3, "Z must be 0"},
      {"too many points", kGood + "2 2\n", 6, "more than 4 points for a 2x2 board"},
      {"too few points", "# X Y\n0 0\n1 0\n0 1\n", 4, "has 3 points, the 2x2 board needs 4"},
  };
  for (const Case& c : cases) {
    INFO("case: " << c.what);
    const std::string path = write_tmp(c.text);
    std::string msg = "(no error)";
    try {
      read_object_points(path, 2, 2, "mm");
    } catch (const InputError& e) {
      msg = e.what();
    }
    std::remove(path.c_str());
    INFO("message: " << msg);
    CHECK(msg.rfind(path + ":" + std::to_string(c.line) + ": ", 0) == 0);
    CHECK(msg.find(c.message) != std::string::npos);
  }
  const std::string long_line = write_tmp("# X Y\n0 0\n1 " + std::string(10000, '0') + "\n0 1\n1 1\n");
  CHECK_THROWS_WITH(read_object_points(long_line, 2, 2, "mm"), long_line + ":3: line longer than 8192 bytes (decal's limit)");
  CHECK_THROWS_AS(read_object_points("/nonexistent/points.txt", 2, 2, "mm"), InputError);
  CHECK_THROWS_AS(read_object_points(write_tmp(kGood), 2, 2, "furlong"), InputError);
}

TEST_CASE("Zhang's object points: 16x16 non-uniform grid in inches", "[objpoints]") {
  const Board b = read_object_points(std::string(DECAL_SOURCE_DIR) + "/samples/zhang/object-points-16x16.txt", 16, 16, "in");
  REQUIRE(b.points.size() == 256u);
  CHECK(b.points[0] == cv::Point3d(0.0, -6.72222, 0.0));
  CHECK(b.points[1].x == 0.5);
  CHECK(b.points[2].x == 0.8888888889);
  // spacing alternates 0.5 / 7/18 in along a row
  CHECK(b.points[3].x - b.points[2].x == Approx(0.5).epsilon(1e-9));
  CHECK(b.points[2].x - b.points[1].x == Approx(7.0 / 18.0).epsilon(1e-8));
  // the extent is 6.7222 in both ways
  CHECK(b.points[15].x == Approx(6.72222).epsilon(1e-6));
  CHECK(b.points[255] == cv::Point3d(6.7222222222, 0.0000022222, 0.0));  // as in Model.txt
  CHECK(b.rows().size() == 16u);
  CHECK(b.diagonals().size() == 2u * 16 - 1 - 4);  // 16x16: diagonals of >= 3 points
}

// The nesting pre-scan: deep YAML, JSON and XML are refused before cv::FileStorage (whose
// recursive parser crashed on 50 000 levels); real files, and brackets inside quotes and
// comments, are not.
#include <catch2/catch.hpp>

#include <string>

#include "core/error.h"
#include "core/io/calibration_yaml.h"
#include "core/io/nesting_depth.h"

using namespace decal;

namespace {
std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}
}  // namespace

TEST_CASE("the depth bound is exact for flow, block, item and XML nesting", "[nesting]") {
  // one block level (the key) plus the brackets
  CHECK_FALSE(nested_deeper_than("a: " + repeat("[", 63) + repeat("]", 63) + "\n", 64));
  CHECK(nested_deeper_than("a: " + repeat("[", 64) + repeat("]", 64) + "\n", 64));
  CHECK(nested_deeper_than("{\"a\":\n" + repeat("{\"b\":\n", 64) + "1" + repeat("}", 65), 64));  // JSON over lines
  std::string block;
  for (int i = 0; i < 65; ++i) block += std::string(i, ' ') + "k:\n";
  CHECK(nested_deeper_than(block, 64));
  CHECK_FALSE(nested_deeper_than(block, 65));
  CHECK(nested_deeper_than("a:\n" + repeat("- ", 64) + "1\n", 64));
  const std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>" + repeat("<a>", 63);  // 64 open
  CHECK_FALSE(nested_deeper_than(xml + "<b/><!-- <c><c> --><![CDATA[<d>]]>1" + repeat("</a>", 63), 64));
  CHECK(nested_deeper_than(xml + "<b>", 64));
}

TEST_CASE("brackets in quotes and comments, and sibling levels, do not count", "[nesting]") {
  CHECK_FALSE(nested_deeper_than("a: '" + repeat("[", 100) + "'\nb: \"" + repeat("{", 100) + "\\\"\"\n", 8));
  CHECK_FALSE(nested_deeper_than("a: 1 # " + repeat("[", 100) + "\n", 8));
  CHECK_FALSE(nested_deeper_than(repeat("a: [[1, 2], [3, 4]]\n", 1000), 3));
  CHECK_FALSE(nested_deeper_than("name: it's [x]\n", 3));  // an apostrophe inside a plain scalar
  std::string siblings;
  for (int i = 0; i < 500; ++i) siblings += "k" + std::to_string(i) + ":\n  rows: 3\n  data: [ 1, 2 ]\n";
  CHECK_FALSE(nested_deeper_than(siblings, 3));
}

TEST_CASE("decal's own YAML passes; a YAML nested 50 000 deep is refused naming the file", "[nesting]") {
  Calibration c;
  c.camera.image_width = 320;
  c.camera.image_height = 200;
  c.method = "zhang";
  c.camera.K = cv::Matx33d(300, 0, 160, 0, 300, 100, 0, 0, 1);
  const std::string own = format_calibration_yaml(c);
  CHECK_FALSE(nested_deeper_than(own, 4));
  CHECK(parse_calibration_yaml(own, "own.yaml").camera.K(0, 2) == 160);
  for (const std::string& deep : {"%YAML:1.0\na: " + repeat("{b: ", 50000) + "1" + repeat("}", 50000) + "\n",
                                  "%YAML:1.0\na: " + repeat("[", 50000) + repeat("]", 50000) + "\n",
                                  "<?xml version=\"1.0\"?>\n<opencv_storage>" + repeat("<a>", 50000) + "</opencv_storage>\n"})
    CHECK_THROWS_WITH(parse_calibration_yaml(deep, "deep.yaml"),
                      "deep.yaml: nested deeper than 64 levels (not a calibration file)");
}

#include <catch2/catch.hpp>

#include <string>

#include "core/error.h"
#include "core/io/calibration_yaml.h"
#include "core/io/yaml_shape.h"

using namespace decal;

TEST_CASE("a YAML text indented left of its first key is refused before OpenCV parses it", "[yaml]") {
  // OpenCV 4.6's parser loops forever on this one (found by fuzzing)
  for (const std::string loops : {"%YAML:1.0\n n: 1\nm  -\n ", "\xEF\xBB\xBF%YAML:1.\n n:\"\"\nm  -\n "}) {
    INFO(loops);  // the second after a UTF-8 byte order mark, which OpenCV skips
    try {
      parse_calibration_yaml(loops, "x.yaml");
      FAIL("not refused");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("x.yaml:3: indented less than the first key") != std::string::npos);
    }
  }
  // what cv::FileStorage writes, comments, directives and document markers pass
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\n---\n# c\na: 1\nb: !!opencv-matrix\n   rows: 1\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\n  a: 1\n  b: 2\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\n  ---\n  a: 1\n...\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("\xEF\xBB\xBF%YAML:1.0\na: 1\nb:\n  - 1\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("<?xml version=\"1.0\"?>\n  <a>1</a>\n<b/>", "y"));
  CHECK_THROWS_AS(refuse_misindented_yaml("%YAML:1.0\n  a: 1\nb: 2\n", "y"), InputError);
  // the first key's column counts after a "---" on its line, as OpenCV counts it
  CHECK_THROWS_AS(refuse_misindented_yaml("%YAML:1.0\n--- a: 1\nb: 2\n", "y"), InputError);
  // JSON and texts OpenCV reads as no format are not its to judge
  CHECK_NOTHROW(refuse_misindented_yaml("  a: 1\nb: 2\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("{\n \"a\": 1\n}\n", "y"));
}

TEST_CASE("text after a YAML document end is refused before OpenCV parses it", "[yaml]") {
  // OpenCV 4.6's parser loops forever on these (found by fuzzing)
  for (const std::string loops : {"%YAML:1.\n n:\"\"\n...-\n", "%YAML:1.0\nn: 1\n...\n-\n", "%YAML:1.0\n  a: 1\n  ...\n- x\n"}) {
    INFO(loops);
    try {
      parse_calibration_yaml(loops, "x.yaml");
      FAIL("not refused");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("x.yaml:") != std::string::npos);
      CHECK(std::string(e.what()).find("text after the document end") != std::string::npos);
    }
  }
  CHECK_THROWS_AS(refuse_misindented_yaml("%YAML:1.0\na: 1\n- \nb: 2\n", "y"), InputError);
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\na:\n   - 1\n   - 2\nb: -1\n", "y"));
  // an end marker with only blanks or comments after it, and "..." inside a line, pass
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\na: 1\n...\n# done\n\n", "y"));
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\na: \"...-\"\nb: 2\n", "y"));
  // decal reads one document: a second one is refused
  CHECK_THROWS_AS(refuse_misindented_yaml("%YAML:1.0\na: 1\n---\nb: 2\n", "y"), InputError);
}

TEST_CASE("texts OpenCV 4.6 loops forever on are refused with the line that ends the top mapping", "[yaml]") {
  // found by fuzzing: "---" shifts the first key to column 4, the next line ends the top mapping
  const std::string loops =
      "%YAML:1.0\n---ibration_time: \"Wed Dec 15 22:45:18 2026\"\nnr_%ML::-idth142e\n-: \"0.1.0\"\n"
      "method: zhang\n";
  try {
    parse_calibration_yaml(loops, "x.yaml");
    FAIL("not refused");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("x.yaml:3: indented less than the first key (column 4)") != std::string::npos);
  }
  // OpenCV takes a '\r' for the end of its line: the first key is the one of line 3 (found by
  // a differential test against OpenCV)
  const std::string cr = "%YAML:1.0\n\ra: [1,#c\n   x..- :x\n }a:--\n   ...\r\n  \xEF\xBB\xBF[]\n";
  CHECK_THROWS_WITH(refuse_misindented_yaml(cr, "x.yaml"), Catch::Contains("x.yaml:4: indented less than the first key (column 4)"));
  CHECK_NOTHROW(refuse_misindented_yaml("%YAML:1.0\r\n---\r\na: 1\r\nb:\r\n   - 2\r\n", "y"));
}

TEST_CASE("texts that YAML reads as structure are written quoted and read back", "[yaml]") {
  Calibration c;
  c.camera.image_width = 640;
  c.camera.image_height = 480;
  c.camera.K = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1);
  c.method = "]hang";
  c.calibration_time = "{not a map";
  const Calibration r = parse_calibration_yaml(format_calibration_yaml(c), "round.yaml");
  CHECK(r.method == "]hang");
  CHECK(r.calibration_time == "{not a map");
}

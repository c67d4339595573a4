// corners.vnl reader/writer: every malformed input names its line, valid inputs give the
// exact numbers, writer -> reader is lossless, and the bundled real data sets read with
// their known counts.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "core/io/corners_io.h"
#include "core/error.h"

using namespace decal;

namespace {

constexpr int kW = 3, kH = 2;  // the small board of the table tests: 6 rows per image

// One image's full block of a 3x2 board, all corners present with level 0. The corners
// (10.5 + j, 20.25 + j), j = 0..rows-1, start at j = k for the k-th letter of the alphabet (A: 0),
// so that views of other names are other views (the same corners twice are refused).
std::string block(const std::string& name, int rows = kW * kH) {
  std::string s;
  const int k = name.empty() ? 0 : ((name[0] - 'A') % rows + rows) % rows;
  for (int i = 0; i < rows; ++i) {
    const int j = (i + k) % rows;
    s += name + " " + std::to_string(10 + j) + ".5 " + std::to_string(20 + j) + ".25 0\n";
  }
  return s;
}

const std::string kLegend = "# filename x y level\n";

// Lines: 1 legend, 2-7 A, 8-13 B, 14-19 C.
std::string good_file() { return kLegend + block("A") + block("B") + block("C"); }

// Replaces line `lineno` (1-based) of `text` with `replacement` (no newline).
std::string with_line(const std::string& text, int lineno, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int i = 1; std::getline(in, l); ++i) out += (i == lineno ? replacement : l) + "\n";
  return out;
}

Observations parse(const std::string& text, int min_views = 3, int w = kW, int h = kH) {
  std::istringstream in(text);
  CornersReadOptions o;
  o.min_views = min_views;
  o.warn_skipped = false;
  return parse_corners_vnl(in, "bad.vnl", w, h, o);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

struct BadCase {
  const char* what;
  std::string text;
  int line;
  const char* message;
};

std::string tmp_path(const std::string& leaf) {
  return "/tmp/decal_corners_test_" + std::to_string(::getpid()) + "_" + leaf;
}

}  // namespace

TEST_CASE("the good table file reads as 3 views", "[corners]") {
  const Observations obs = parse(good_file());
  REQUIRE(obs.views.size() == 3);
  CHECK(obs.width == kW);
  CHECK(obs.height == kH);
  CHECK(obs.views[1].name == "B");
  CHECK(obs.views[1].points[4] == cv::Point2d(15.5, 25.25));  // B starts at j = 1
  CHECK(obs.views[2].count_present() == 6);
  CHECK(obs.skipped.empty());
}

TEST_CASE("malformed corner files give FILE:LINE and the problem", "[corners]") {
  const std::string g = good_file();
  const std::string two_views = kLegend + block("A") + block("B");
  const std::vector<BadCase> cases = {
      {"empty file", "", 1, "empty file"},
      {"only comments", "## just a comment\n## another\n", 2, "no legend"},
      {"only blank lines", "\n  \n", 2, "no legend"},
      {"legend without level", "# filename x y\n" + block("A"), 1, "legend is '# filename x y'"},
      {"legend with an extra column", "# filename x y level weight\n" + block("A"), 1, "expected '# filename x y level'"},
      {"legend misspelt", "# file x y level\n" + block("A"), 1, "legend is"},
      {"legend columns swapped", "# filename y x level\n" + block("A"), 1, "legend is"},
      {"legend of another tool", "# x y z\n", 1, "legend is"},
      {"data before the legend", "A 1 2 0\n" + kLegend + block("A"), 1, "data before the legend"},
      {"no legend at all", block("A"), 1, "data before the legend"},
      {"second legend", g + kLegend + block("D"), 20, "second legend line (first at line 1"},
      {"three columns", with_line(g, 3, "A 1 2"), 3, "got 3"},
      {"five columns", with_line(g, 3, "A 1 2 0 9"), 3, "got 5"},
      {"one column", with_line(g, 4, "A"), 4, "got 1"},
      {"two columns", with_line(g, 9, "B 1"), 9, "got 2"},
      {"x not a number", with_line(g, 3, "A abc 2 0"), 3, "x 'abc' is not a number"},
      {"y with two points", with_line(g, 3, "A 1 1.2.3 0"), 3, "y '1.2.3' is not a number"},
      {"x with decimal comma", with_line(g, 5, "A 1,5 2 0"), 5, "x '1,5' is not a number"},
      {"x is a bare dot", with_line(g, 5, "A . 2 0"), 5, "x '.' is not a number"},
      {"x with dangling exponent", with_line(g, 5, "A 1e 2 0"), 5, "x '1e' is not a number"},
      {"x with double sign", with_line(g, 5, "A --1 2 0"), 5, "x '--1' is not a number"},
      {"x in hex", with_line(g, 5, "A 0x10 2 0"), 5, "x '0x10' is not a number"},
      {"x is nan", with_line(g, 6, "A nan 2 0"), 6, "x 'nan' is not finite"},
      {"y is NaN", with_line(g, 6, "A 1 NaN 0"), 6, "y 'NaN' is not finite"},
      {"x is inf", with_line(g, 6, "A inf 2 0"), 6, "x 'inf' is not finite"},
      {"y is -infinity", with_line(g, 6, "A 1 -infinity 0"), 6, "is not finite"},
      {"x overflows", with_line(g, 7, "A 1e999 2 0"), 7, "x '1e999' is out of range"},
      {"x given but y dash", with_line(g, 10, "B 1 - 0"), 10, "x is given but y is '-'"},
      {"x dash but y given", with_line(g, 10, "B - 2 0"), 10, "x is '-' but y is given"},
      {"x dash y given level dash", with_line(g, 10, "B - 2 -"), 10, "x is '-' but y is given"},
      {"level fractional", with_line(g, 11, "B 1 2 1.5"), 11, "level '1.5' is not an integer"},
      {"level a word", with_line(g, 11, "B 1 2 abc"), 11, "level 'abc' is not an integer"},
      {"level in exponent form", with_line(g, 11, "B 1 2 2e1"), 11, "level '2e1' is not an integer"},
      {"level a lone sign", with_line(g, 11, "B 1 2 +"), 11, "level '+' is not an integer"},
      {"level too large", with_line(g, 11, "B 1 2 99"), 11, "level 99 is out of range"},
      {"level absurdly large", with_line(g, 11, "B 1 2 123456789012345"), 11, "is out of range"},
      {"image changes mid-block", kLegend + block("A", 4) + block("B") + block("C"), 6,
       "image changes mid-block: image 'A' has 4 of the 6 rows of a 3x2 board (block started at line 2)"},
      {"file ends mid-block", kLegend + block("A") + block("B") + block("C", 5), 18,
       "file ends inside a block: image 'C' has 5 of the 6 rows"},
      {"file ends after one data row", kLegend + block("A") + block("B") + block("C", 1), 14, "file ends inside a block"},
      {"block too long", kLegend + block("A", 7) + block("B") + block("C"), 8, "image 'A' has more than 6 rows"},
      {"image twice in a row", kLegend + block("A") + block("A") + block("B") + block("C"), 8, "has more than 6 rows"},
      {"image twice apart", kLegend + block("A") + block("B") + block("A") + block("C"), 14,
       "image 'A' appears again (its block started at line 2)"},
      {"no-detection row of a seen image", g + "A - - -\n", 20, "image 'A' appears again"},
      {"no-detection row inside a block", kLegend + block("A", 3) + "Z - - -\n" + block("A", 3) + block("B") + block("C"), 5,
       "image changes mid-block: image 'A' has 3 of the 6 rows"},
      {"single row with level is not a no-detection marker", kLegend + "Z - - 0\n" + g.substr(kLegend.size()), 3,
       "image 'Z' has 1 of the 6 rows"},
      {"too few images", two_views, 13, "only 2 usable images (with detected corners), at least 3 needed"},
      {"too few images after a skip", two_views + "Z - - -\n", 14, "only 2 usable images"},
      {"legend only", kLegend, 1, "only 0 usable images"},
      {"view with 3 corners", with_line(with_line(with_line(g, 8, "B - - -"), 9, "B - - -"), 10, "B - - -"), 8,
       "image 'B' has only 3 detected corners, at least 4 needed"},
      {"view with 1 corner", with_line(with_line(with_line(with_line(with_line(g, 2, "A - - -"), 3, "A - - -"), 4, "A - - -"), 5, "A - - -"), 6, "A 1 2 -1"),
       2, "image 'A' has only 1 detected corner, at least"},
      {"filename is a dash", with_line(g, 14, "- 1 2 0"), 14, "filename is '-'"},
      {"control character", with_line(g, 12, "B 1\x01 2 0"), 12, "control character (code 1)"},
      {"NUL byte", with_line(g, 12, std::string("B 1 2 0\0", 8)), 12, "control character (code 0)"},
      {"CRLF file keeps line numbers", "# filename x y level\r\nA 1 2 0\r\nA 1 x 0\r\n", 3, "y 'x' is not a number"},
      {"concatenated with a header comment", g + "## second file\n" + kLegend, 21, "second legend"},
  };
  REQUIRE(cases.size() >= 40);
  for (const BadCase& c : cases) {
    INFO("case: " << c.what);
    const std::string msg = error_of(c.text);
    const std::string prefix = "bad.vnl:" + std::to_string(c.line) + ": ";
    INFO("message: " << msg);
    CHECK(msg.rfind(prefix, 0) == 0);
    CHECK(msg.find(c.message) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);  // one line
  }
}

TEST_CASE("levels map to weights 0.5^level and dashes to missing", "[corners]") {
  const std::string text = kLegend +
                           "A 1 2 0\n"      // weight 1
                           "A 3 4 0\n"      // 1
                           "A 5 6 1\n"      // 0.5
                           "A 7 8 3\n"      // 0.125
                           "A 9 10 -1\n"    // negative level: missing (mrcal)
                           "A - - -\n"      // missing
                           + block("B") + block("C");
  const Observations obs = parse(text);
  REQUIRE(obs.views.size() == 3);
  const View& a = obs.views[0];
  CHECK(a.weights == std::vector<double>{1.0, 1.0, 0.5, 0.125, 0.0, 0.0});
  CHECK(a.count_present() == 4);
  CHECK(a.present(3));
  CHECK_FALSE(a.present(4));
  CHECK(a.points[3] == cv::Point2d(7, 8));
  // "- - 2": missing whatever the level
  const Observations o2 = parse(with_line(good_file(), 2, "A - - 2"));
  CHECK(o2.views[0].weights[0] == 0.0);
  CHECK(o2.views[0].count_present() == 5);
}

TEST_CASE("a '-' level is a corner to ignore, as mrcal reads it (mrcal-cull-corners)", "[corners]") {
  const Observations o = parse(with_line(good_file(), 3, "A 11.5 21.25 -"));
  CHECK(o.views[0].weights == std::vector<double>{1.0, 0.0, 1.0, 1.0, 1.0, 1.0});
  CHECK(o.views[0].count_present() == 5);
  // a view whose every level is '-' has no detection: skipped
  std::string culled;
  for (int i = 0; i < kW * kH; ++i) culled += "Z " + std::to_string(i) + " 1 -\n";
  const Observations o2 = parse(kLegend + culled + block("A") + block("B") + block("C"));
  CHECK(o2.views.size() == 3);
  CHECK(o2.skipped == std::vector<std::string>{"Z"});
  // the writer never writes '-' for a present corner: weight 1 is level 0
  const std::string text = format_corners_vnl(o);
  CHECK(text.find("A 10.5 20.25 0\n") != std::string::npos);
  CHECK(text.find("A - - -\n") != std::string::npos);
}

TEST_CASE("corners off the --image-size imager are an error naming the line and the size", "[corners]") {
  // block() corners: x 10.5 .. 15.5, y 20.25 .. 25.25
  const auto read_with = [](const std::string& text, cv::Size size) {
    std::istringstream in(text);
    CornersReadOptions o;
    o.warn_skipped = false;
    o.image_size = size;
    return parse_corners_vnl(in, "c.vnl", kW, kH, o);
  };
  CHECK(read_with(good_file(), {640, 480}).views.size() == 3);
  CHECK(read_with(good_file(), {16, 26}).views.size() == 3);  // x <= 15.5 = W - 0.5
  CHECK(read_with(good_file(), {14, 24}).views.size() == 3);  // 1.5 px over: inside the margin
  CHECK_THROWS_WITH(read_with(good_file(), {13, 480}),
                    "c.vnl:7: corner (15.5, 25.25) of image 'A' is outside the 13x480 image (--image-size wrong, or "
                    "width and height swapped?)");
  CHECK_THROWS_WITH(read_with(good_file(), {1, 1}), Catch::StartsWith("c.vnl:2: corner (10.5, 20.25)"));
  CHECK_THROWS_WITH(read_with(with_line(good_file(), 9, "B -3.1 22 0"), {640, 480}),
                    Catch::StartsWith("c.vnl:9: corner (-3.1, 22)"));
  // a corner to ignore is not checked
  CHECK(read_with(with_line(good_file(), 9, "B -3.1 22 -"), {640, 480}).views[1].count_present() == 5);
}

TEST_CASE("views the pipeline cannot use are refused with their line", "[corners]") {
  // 4x3 board: 12 rows per image; lines 1 legend, 2-13 A, 14-25 B, 26-37 C (A's moved by 1 px in x)
  const auto blk = [](const std::string& name, int missing_from) {
    std::string t;
    for (int i = 0; i < 12; ++i)
      t += i >= missing_from ? name + " - - -\n" : name + " " + std::to_string(10 * (i % 4) + (name == "C")) + " " + std::to_string(10 * (i / 4)) + " 0\n";
    return t;
  };
  const std::string text = kLegend + blk("A", 12) + blk("B", 7) + blk("C", 12);
  std::istringstream in(text);
  CornersReadOptions o;
  o.min_corners_per_view = kMinCornersProjective;
  CHECK_THROWS_WITH(parse_corners_vnl(in, "p.vnl", 4, 3, o),
                    "p.vnl:14: image 'B' has only 7 detected corners, at least 8 needed by the projective correction");
  std::istringstream in2(text);
  CHECK(parse_corners_vnl(in2, "p.vnl", 4, 3).views.size() == 3);  // 7 corners make a homography
  // all corners on one board row
  std::istringstream in3(kLegend + blk("A", 12) + blk("B", 4) + blk("C", 12));
  CHECK_THROWS_WITH(parse_corners_vnl(in3, "p.vnl", 4, 3), Catch::StartsWith("p.vnl:14: image 'B': its detected corners lie on one board row or column"));
}

TEST_CASE("limits: long lines and too many images are refused before they are held", "[corners]") {
  const std::string long_line = "A " + std::string(kMaxLineBytes, '1') + " 2 0\n";
  CHECK_THROWS_WITH(parse(kLegend + block("A") + long_line), Catch::StartsWith("bad.vnl:8: line longer than 8192 bytes"));
  const auto skip_line = [](size_t bytes) { return "Z" + std::string(bytes - 7, 'z') + " - - -"; };
  REQUIRE(skip_line(kMaxLineBytes).size() == kMaxLineBytes);
  CHECK(parse(kLegend + skip_line(kMaxLineBytes) + "\n" + good_file().substr(kLegend.size())).views.size() == 3);
  CHECK(parse(kLegend + skip_line(kMaxLineBytes - 1) + "\r\n" + good_file().substr(kLegend.size())).views.size() == 3);  // the CR counts
  CHECK_THROWS_WITH(parse(kLegend + skip_line(kMaxLineBytes + 1) + "\n" + good_file().substr(kLegend.size())),
                    Catch::StartsWith("bad.vnl:2: line longer than"));
  CHECK(parse(good_file() + skip_line(kMaxLineBytes)).skipped.size() == 1);  // the last line, without '\n'
  std::string many = kLegend;
  for (long i = 0; i <= kMaxViews; ++i) many += "i" + std::to_string(i) + " - - -\n";
  CHECK_THROWS_WITH(parse(many), "bad.vnl:" + std::to_string(kMaxViews + 2) + ": more than 100000 images in all (decal's limit)");
}

TEST_CASE("several corner files: the same file twice and an image in two files are refused", "[corners]") {
  const std::string a = tmp_path("a.vnl"), b = tmp_path("b.vnl"), link = tmp_path("link.vnl");
  std::ofstream(a) << good_file();
  std::ofstream(b) << kLegend + block("D") + block("B");
  std::remove(link.c_str());
  REQUIRE(::symlink(a.c_str(), link.c_str()) == 0);
  CornersReadOptions o;
  o.warn_skipped = false;
  CHECK_THROWS_WITH(read_corners_files({a, a}, kW, kH, o), a + ": corner file given twice");
  CHECK_THROWS_WITH(read_corners_files({a, link}, kW, kH, o),
                    link + ": is the same file as " + a + " (corner file given twice)");
  CHECK_THROWS_WITH(read_corners_files({a, b}, kW, kH, o), b + ":8: image 'B' is also in " + a + " (line 8)");
  std::ofstream(b) << kLegend + block("D") + block("E");
  const Observations five = read_corners_files({a, b}, kW, kH, o);
  REQUIRE(five.views.size() == 5);
  CHECK(five.views[3].name == "D");
  std::ofstream(a) << kLegend + block("A");
  std::ofstream(b) << kLegend + block("B");
  CHECK_THROWS_WITH(read_corners_files({a, b}, kW, kH, o), Catch::Contains("2 images with detections in the 2 corner files, at least 3"));
  for (const auto& p : {a, b, link}) std::remove(p.c_str());
}


TEST_CASE("comments, blank lines, CRLF and a BOM are accepted", "[corners]") {
  const std::string base = good_file();
  std::string crlf;
  for (char c : base) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::string commented = "#!/usr/bin/env vnl-filter\n## made by hand\n#\n" + kLegend + block("A") +
                          "\n   \n## between images\n# a plain comment after the legend\n" + block("B") + block("C");
  const std::string compact_legend = "#filename x y level\n" + base.substr(kLegend.size());
  const std::string tabs = with_line(base, 2, "A\t10.5\t20.25\t0");
  const std::string bom = "\xEF\xBB\xBF" + base;
  const Observations ref = parse(base);
  for (const std::string& t : {crlf, commented, compact_legend, tabs, bom}) {
    const Observations o = parse(t);
    REQUIRE(o.views.size() == 3);
    for (size_t v = 0; v < 3; ++v) {
      CHECK(o.views[v].name == ref.views[v].name);
      CHECK(o.views[v].points == ref.views[v].points);
      CHECK(o.views[v].weights == ref.views[v].weights);
    }
  }
}

TEST_CASE("images without detection are skipped with a warning on stderr", "[corners]") {
  const std::string text = kLegend + "first.png - - -\n" + block("A") + "mid.png - - -\n" + block("B") +
                           block("C") + std::string("allmissing.png - - -\n") + "allmissing.png - - -\n" +
                           "allmissing.png - - -\nallmissing.png - - -\nallmissing.png - - -\nallmissing.png - - -\n";
  std::istringstream in(text);
  std::ostringstream captured;
  std::streambuf* old = std::cerr.rdbuf(captured.rdbuf());
  Observations obs;
  try {
    obs = parse_corners_vnl(in, "cams.vnl", kW, kH);
  } catch (...) {
    std::cerr.rdbuf(old);
    throw;
  }
  std::cerr.rdbuf(old);
  REQUIRE(obs.views.size() == 3);
  CHECK(obs.skipped == std::vector<std::string>{"first.png", "mid.png", "allmissing.png"});
  CHECK(captured.str() ==
        "decal: warning: cams.vnl: image first.png has no detection, skipped\n"
        "decal: warning: cams.vnl: image mid.png has no detection, skipped\n"
        "decal: warning: cams.vnl: image allmissing.png has no detection, skipped\n");
}

TEST_CASE("min_views is honoured", "[corners]") {
  const std::string two = kLegend + block("A") + block("B");
  CHECK(parse(two, 2).views.size() == 2);
  CHECK_THROWS_AS(parse(two, 3), InputError);
}

TEST_CASE("writer then reader is lossless", "[corners]") {
  Observations obs;
  obs.width = 4;
  obs.height = 3;
  const double awkward[] = {0.1, 1.0 / 3.0, 639.99999999999989, -0.0, 1e-300, 123456.78901234567, 2.0 / 7.0};
  for (int v = 0; v < 4; ++v) {
    View view;
    view.name = "img" + std::to_string(v) + ".png";
    for (int i = 0; i < 12; ++i) {
      view.points.emplace_back(awkward[(i + v) % 7] * (i + 1), awkward[(i * 3 + v) % 7] + v);
      view.weights.push_back(i == 5 ? 0.0 : (i % 3 == 0 ? 0.25 : 1.0));
    }
    view.points[5] = {0, 0};  // missing points read back as (0,0)
    obs.views.push_back(view);
  }
  obs.skipped = {"nothing.png"};
  const std::string path = tmp_path("roundtrip.vnl");
  write_corners_vnl(path, obs, "written by the test\nsecond line");
  std::ifstream f(path);
  std::string first, second, legend;
  std::getline(f, first);
  std::getline(f, second);
  std::getline(f, legend);
  CHECK(first == "## written by the test");
  CHECK(second == "## second line");
  CHECK(legend == "# filename x y level");
  CornersReadOptions o;
  o.warn_skipped = false;
  const Observations back = read_corners_vnl(path, 4, 3, o);
  std::remove(path.c_str());
  REQUIRE(back.views.size() == obs.views.size());
  for (size_t v = 0; v < obs.views.size(); ++v) {
    CHECK(back.views[v].name == obs.views[v].name);
    CHECK(back.views[v].weights == obs.views[v].weights);
    for (size_t i = 0; i < 12; ++i) {  // %.17g: bit-exact
      CHECK(back.views[v].points[i].x == obs.views[v].points[i].x);
      CHECK(back.views[v].points[i].y == obs.views[v].points[i].y);
    }
  }
  CHECK(back.skipped == obs.skipped);
  // and the text is a fixed point
  CHECK(format_corners_vnl(back) == format_corners_vnl(obs));
}

TEST_CASE("writer writes levels mrcal reads and rejects what it cannot write", "[corners]") {
  Observations obs;
  obs.width = 2;
  obs.height = 2;
  View v;
  v.name = "a.png";
  v.points = {{1, 2}, {3, 4}, {5, 6}, {7, 8}};
  v.weights = {1.0, 0.5, 0.0, 0.125};
  obs.views.push_back(v);
  CHECK(format_corners_vnl(obs) ==
        "# filename x y level\na.png 1 2 0\na.png 3 4 1\na.png - - -\na.png 7 8 3\n");
  Observations bad = obs;
  bad.views[0].name = "has space.png";
  CHECK_THROWS_AS(format_corners_vnl(bad), InputError);
  bad = obs;
  bad.views[0].name = "#x";
  CHECK_THROWS_AS(format_corners_vnl(bad), InputError);
  bad = obs;
  bad.views[0].points.pop_back();
  CHECK_THROWS_AS(format_corners_vnl(bad), InputError);
  bad = obs;
  bad.views[0].points[0].x = std::nan("");
  CHECK_THROWS_AS(format_corners_vnl(bad), InputError);
  CHECK_THROWS_WITH(write_corners_vnl("/nonexistent-dir/x.vnl", obs), Catch::Contains("/nonexistent-dir/x.vnl"));
}

TEST_CASE("a missing file names the file", "[corners]") {
  CHECK_THROWS_WITH(read_corners_vnl("/nonexistent/corners.vnl", 9, 6),
                    Catch::StartsWith("/nonexistent/corners.vnl: cannot open"));
}

TEST_CASE("the OpenCV left sample set reads with its 13 views", "[corners]") {
  const std::string path = std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left/corners.vnl";
  const Observations obs = read_corners_vnl(path, 9, 6);
  REQUIRE(obs.views.size() == 13);
  CHECK(obs.skipped.empty());
  int total = 0;
  for (const View& v : obs.views) total += v.count_present();
  CHECK(total == 13 * 54);
  CHECK(obs.views.front().name == "left01.jpg");
  CHECK(obs.views[9].name == "left11.jpg");  // there is no left10
  CHECK(obs.views.back().name == "left14.jpg");
  CHECK(obs.views[0].points[0] == cv::Point2d(244.4053192138672, 94.13685607910156));
  CHECK(obs.views[0].weights[0] == 1.0);
  // the wrong board size is caught at the first row past the block (legend on line 3)
  CHECK_THROWS_WITH(read_corners_vnl(path, 9, 5), Catch::StartsWith(path + ":49: image 'left01.jpg' has more than 45 rows"));
  CHECK_THROWS_WITH(read_corners_vnl(path, 10, 6), Catch::StartsWith(path + ":58: image changes mid-block"));
}

TEST_CASE("Zhang's data reads as 5 views of 256 corners in both layouts", "[corners]") {
  const std::string dir = std::string(DECAL_SOURCE_DIR) + "/samples/zhang/";
  const Observations grid = read_corners_vnl(dir + "corners-16x16.vnl", 16, 16);
  REQUIRE(grid.views.size() == 5);
  for (const View& v : grid.views) CHECK(v.count_present() == 256);
  CHECK(grid.views[0].name == "CalibIm1.png");
  CHECK(grid.views[4].name == "CalibIm5.png");
  CHECK(grid.views[0].points[0] == cv::Point2d(83.91124369483907, 24.449609965519024));
  CHECK(grid.views[0].points[1] == cv::Point2d(111.79005415568118, 23.257341560463768));
  // the 122x122 lattice: 14884 rows per image, 256 of them present
  const Observations lattice = read_corners_vnl(dir + "corners.vnl", 122, 122);
  REQUIRE(lattice.views.size() == 5);
  for (const View& v : lattice.views) {
    CHECK(v.points.size() == 14884u);
    CHECK(v.count_present() == 256);
  }
}

TEST_CASE("the fisheye JY corners read as 34 views of 8x6", "[corners]") {
  const Observations obs =
      read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/samples/fisheye-jy/corners.vnl", 8, 6);
  REQUIRE(obs.views.size() == 34);
  for (const View& v : obs.views) CHECK(v.count_present() == 48);
  CHECK(obs.views[0].name == "stereo_pair_000.jpg");
  CHECK(obs.views[0].points[0] == cv::Point2d(537.518310546875, 378.5863342285156));
}

TEST_CASE("random mutations of a valid file either read consistently or name a line", "[corners]") {
  const std::string base = good_file();
  const std::string alphabet = "AB- .0123456789eE#\t\r\nnaxy+";
  std::mt19937 rng(20261213);
  const auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string t = base;
    const int edits = 1 + static_cast<int>(pick(3));
    for (int e = 0; e < edits && !t.empty(); ++e) {
      const size_t at = pick(t.size());
      switch (pick(4)) {
        case 0: t.erase(at, 1); break;
        case 1: t.insert(at, 1, alphabet[pick(alphabet.size())]); break;
        case 2: t[at] = alphabet[pick(alphabet.size())]; break;
        default: {  // duplicate or drop a whole line
          const size_t s = t.rfind('\n', at) == std::string::npos ? 0 : t.rfind('\n', at) + 1;
          const size_t end = t.find('\n', at);
          const std::string line = t.substr(s, end == std::string::npos ? std::string::npos : end - s + 1);
          if (pick(2)) t.insert(s, line);
          else t.erase(s, line.size());
        }
      }
    }
    long lines = 0;
    for (char c : t) lines += c == '\n';
    try {
      const Observations o = parse(t);
      ++accepted;
      REQUIRE(o.views.size() >= 3);
      for (const View& v : o.views) {
        REQUIRE(v.points.size() == 6u);
        REQUIRE(v.weights.size() == 6u);
        REQUIRE(v.count_present() >= 4);
      }
    } catch (const InputError& e) {
      ++rejected;
      const std::string msg = e.what();
      INFO("input:\n" << t << "\nmessage: " << msg);
      REQUIRE(msg.rfind("bad.vnl:", 0) == 0);
      const long line = std::strtol(msg.c_str() + 8, nullptr, 10);
      REQUIRE(line >= 1);
      REQUIRE(line <= std::max(1L, lines + 1));
      REQUIRE(msg.find('\n') == std::string::npos);
    }
  }
  CHECK(accepted > 100);  // the mutations are not all fatal ...
  CHECK(rejected > 1000); // ... and most are caught
}

TEST_CASE("the same view under two names is refused, naming both blocks", "[corners]") {
  // B's block again under the name Z, after C: lines 20-25.
  std::istringstream b(block("B"));
  std::string z;
  for (std::string l; std::getline(b, l);) z += "Z" + l.substr(1) + "\n";
  CHECK(error_of(good_file() + z) == "bad.vnl:20: image 'Z' has the same corners as image 'B' (bad.vnl:8): the same view given twice");
  // One corner moved by 1e-9 px is another view; a corner missing in one of them too.
  CHECK(parse(good_file() + with_line(z, 3, "Z 13.500000001 23.25 0")).views.size() == 4);
  CHECK(parse(good_file() + with_line(z, 3, "Z - - -")).views.size() == 4);
}

// Inputs of the calibration YAML that were read wrongly. Image names that YAML would read as something else ('[' and '{' start structures for
// FileStorage's operator<<, '*' '&' '!' '%' '@' '|' '>' ... are YAML indicators) are
// quoted by the writer, so that cv::FileStorage and decal's reader give them back.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"

using namespace decal;

namespace {

Calibration with_names(const std::vector<std::string>& names) {
  Calibration c;
  c.camera.image_width = 640;
  c.camera.image_height = 480;
  c.board_width = 9;
  c.board_height = 6;
  c.square_size = 25;
  c.length_unit = "mm";
  c.method = "zhang";
  c.camera.K = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1);
  c.opencv8 = std::vector<double>(8, 0.0);
  c.image_names = names;
  for (size_t i = 0; i < names.size(); ++i) {
    c.poses.push_back({cv::Vec3d(0.1, -0.2, 0.3), cv::Vec3d(-70, 100, 400 + i)});
    c.per_view_rms.push_back(0.2);
  }
  return c;
}

}  // namespace

TEST_CASE("image names with YAML's special characters round-trip through cv::FileStorage", "[yaml]") {
  const std::vector<std::string> names = {
      "[a.png", "{b}.png", "]c.png", "}d.png", "[e]", "{f: 1}", "*g.png", "&h.png", "!i.png", "!!j", "%k.png",
      "@l.png", "`m.png", "|n.png", ">o.png", "?p.png", ",q.png", ":r.png", "-s.png", "- t.png", "u: v.png",
      "w #x.png", "'y.png", "\"z.png", "a'b\"c.png", "back\\slash.png", "123", "1e5", "0x10", "true", "null", "~",
      "left01.jpg", "dir/with:colon.png", "caf\xC3\xA9.png"};
  const std::string text = format_calibration_yaml(with_names(names));
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  REQUIRE(fs.isOpened());
  const cv::FileNode seq = fs["image_names"];
  REQUIRE(seq.isSeq());
  REQUIRE(seq.size() == names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    INFO("name " << names[i]);
    REQUIRE(seq[static_cast<int>(i)].isString());
    CHECK(static_cast<std::string>(seq[static_cast<int>(i)]) == names[i]);
  }
  // the keys after image_names are still there (the sequence was closed where it should be)
  CHECK(static_cast<int>(fs["nr_of_frames"]) == static_cast<int>(names.size()));
  CHECK(static_cast<std::string>(fs["method"]) == "zhang");
  // and decal's own reader
  const std::string path = "/tmp/decal_yaml_names_" + std::to_string(::getpid()) + ".yaml";
  write_calibration_yaml(path, with_names(names));
  const Calibration back = read_calibration_yaml(path);
  std::remove(path.c_str());
  CHECK(back.image_names == names);
}

TEST_CASE("a name FileStorage cannot store is refused before writing", "[yaml]") {
  CHECK_THROWS_WITH(format_calibration_yaml(with_names({"'quoted'"})), Catch::Contains("starts and ends with a quote"));
  CHECK_THROWS_WITH(format_calibration_yaml(with_names({"\"q\""})), Catch::Contains("starts and ends with a quote"));
}

TEST_CASE("a named distortion model without distortion_params is an error, not 'no distortion'", "[yaml]") {
  Calibration c = with_names({"a.png", "b.png", "c.png"});
  c.camera.distortion = std::shared_ptr<DistortionModel>(
      make_distortion_model("poly-r2", {-0.2}, DistortionModel::Domain::Normalized, {0, 0}).release());
  std::string text = format_calibration_yaml(c);
  const std::string path = "/tmp/decal_yaml_noparams_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  CHECK(read_calibration_yaml(path).camera.distortion->params() == std::vector<double>{-0.2});
  const size_t at = text.find("\ndistortion_params:") + 1;  // the key, not its comment
  REQUIRE(at != std::string::npos + 1);
  text.erase(at, text.find('\n', text.find(']', at)) - at + 1);  // the key and its matrix
  std::ofstream(path) << text;
  CHECK_THROWS_WITH(read_calibration_yaml(path), path + ": missing key distortion_params");
  std::remove(path.c_str());
}

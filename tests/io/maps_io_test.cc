// The maps file of decal undistort --maps: the .yaml.gz is a gzip stream cv::FileStorage reads
// back to the same maps, the .bin has the documented little-endian layout and its reader gives
// exactly the maps the YAML holds; names and damaged files are refused with InputError.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "core/error.h"
#include "core/io/maps_io.h"
#include "support/temp_dir.h"

using namespace decal;
namespace fs = std::filesystem;

namespace {

using decal::testing::TempDir;

void write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// 37 x 23 maps with fractional entries of every size and the -1 of "no projection"
MapsFile example_maps() {
  MapsFile m;
  m.new_K = cv::Matx33d(412.25, 0, 18.5, 0, 410.125, 11.0, 0, 0, 1);
  m.map1.create(23, 37, CV_32FC1);
  m.map2.create(23, 37, CV_32FC1);
  for (int v = 0; v < 23; ++v)
    for (int u = 0; u < 37; ++u) {
      m.map1.at<float>(v, u) = u == 0 ? -1.0f : static_cast<float>(u * 1.0137 + 0.001 * v * v);
      m.map2.at<float>(v, u) = u == 0 ? -1.0f : static_cast<float>(v * 0.9871 - 1e-4 * u * u + 1e-7);
    }
  return m;
}

double max_difference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

}  // namespace

TEST_CASE("maps: the .yaml.gz is gzip that cv::FileStorage reads back to the same maps", "[io][maps]") {
  TempDir dir;
  const MapsFile m = example_maps();
  const std::string gz = format_maps_file(dir / "m.yaml.gz", m);
  REQUIRE(gz.size() > 2);
  CHECK(static_cast<unsigned char>(gz[0]) == 0x1f);  // the gzip magic
  CHECK(static_cast<unsigned char>(gz[1]) == 0x8b);
  const std::string text = format_maps_file(dir / "m.yaml", m);
  CHECK(gz.size() < text.size() / 2);
  write(dir / "m.yaml.gz", gz);
  cv::FileStorage fs(dir / "m.yaml.gz", cv::FileStorage::READ);
  REQUIRE(fs.isOpened());
  CHECK(static_cast<int>(fs["image_width"]) == 37);
  CHECK(static_cast<int>(fs["image_height"]) == 23);
  cv::Mat map1, map2, K;
  fs["map1"] >> map1;
  fs["map2"] >> map2;
  fs["new_camera_matrix"] >> K;
  REQUIRE(map1.type() == CV_32FC1);
  CHECK(max_difference(map1, m.map1) == 0);
  CHECK(max_difference(map2, m.map2) == 0);
  CHECK(cv::norm(K, cv::Mat(m.new_K), cv::NORM_INF) == 0);
}

TEST_CASE("maps: the .bin layout, and its reader gives the maps of the YAML", "[io][maps]") {
  TempDir dir;
  const MapsFile m = example_maps();
  const std::string bin = format_maps_file(dir / "m.bin", m);
  REQUIRE(bin.size() == 96 + 8 * 37 * 23);
  CHECK(bin.substr(0, 8) == "DECALMAP");
  auto u32 = [&](size_t at) {
    return uint32_t(uint8_t(bin[at])) | uint32_t(uint8_t(bin[at + 1])) << 8 | uint32_t(uint8_t(bin[at + 2])) << 16 |
           uint32_t(uint8_t(bin[at + 3])) << 24;
  };
  CHECK(u32(8) == 1);
  CHECK(u32(12) == 37);
  CHECK(u32(16) == 23);
  CHECK(u32(20) == 96);
  double fx;
  std::memcpy(&fx, &bin[24], 8);  // little-endian host (x86, arm64)
  CHECK(fx == 412.25);
  float first_map2;
  std::memcpy(&first_map2, &bin[96 + 4 * 37 * 23 + 4], 4);  // map2 (v = 0, u = 1)
  CHECK(first_map2 == m.map2.at<float>(0, 1));

  write(dir / "m.bin", bin);
  write(dir / "m.yaml", format_maps_file(dir / "m.yaml", m));
  const MapsFile b = read_maps_binary(dir / "m.bin");
  cv::FileStorage fs(dir / "m.yaml", cv::FileStorage::READ);
  cv::Mat map1, map2;
  fs["map1"] >> map1;
  fs["map2"] >> map2;
  REQUIRE(b.map1.size() == map1.size());
  CHECK(max_difference(b.map1, map1) == 0);
  CHECK(max_difference(b.map2, map2) == 0);
  CHECK(b.new_K == m.new_K);

  // damaged files
  write(dir / "short.bin", bin.substr(0, bin.size() - 4));
  CHECK_THROWS_WITH(read_maps_binary(dir / "short.bin"), Catch::Contains("must be 6904 bytes, the file has 6900"));
  std::string other = bin;
  other[0] = 'X';
  write(dir / "magic.bin", other);
  CHECK_THROWS_WITH(read_maps_binary(dir / "magic.bin"), Catch::Contains("not a decal binary maps file"));
  other = bin;
  other[8] = 2;
  write(dir / "version.bin", other);
  CHECK_THROWS_WITH(read_maps_binary(dir / "version.bin"), Catch::Contains("version 2, expected 1"));
  CHECK_THROWS_AS(read_maps_binary(dir / "absent.bin"), InputError);
}

TEST_CASE("maps: the format from the name", "[io][maps]") {
  CHECK(maps_file_format("a.yaml").format == MapsFormat::Yaml);
  CHECK_FALSE(maps_file_format("a.yml").gzip);
  CHECK(maps_file_format("d/a.xml.gz").format == MapsFormat::Xml);
  CHECK(maps_file_format("d/a.xml.gz").gzip);
  CHECK(maps_file_format("a.json.gz").format == MapsFormat::Json);
  CHECK(maps_file_format("a.bin").format == MapsFormat::Binary);
  CHECK_THROWS_WITH(maps_file_format("a.bin.gz"), Catch::Contains("must end in"));
  CHECK_THROWS_WITH(maps_file_format("a.txt"), Catch::Contains("must end in"));
  CHECK_THROWS_AS(maps_file_format("a.gz"), InputError);
}

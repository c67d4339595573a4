// The one image reader: what it refuses (CRC, corrupt data, truncation) names the file and
// the problem; what it reads keeps the file's channels (alpha too) and depth.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/imaging/image_check.h"
#include "core/imaging/image_io.h"

using namespace decal;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("decal_image_io_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::vector<unsigned char>& bytes) const {
    std::ofstream(path / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    return (path / name).string();
  }
};

cv::Mat pattern(int type) {
  cv::Mat m(48, 64, type);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(type == CV_16UC3 ? 65535 : 255));
  return m;
}

std::vector<unsigned char> encoded(const std::string& ext, const cv::Mat& m) {
  std::vector<unsigned char> b;
  REQUIRE(cv::imencode(ext, m, b));
  return b;
}

}  // namespace

TEST_CASE("image reader: channels and depth as stored", "[image_io]") {
  TempDir t;
  const cv::Mat bgra = pattern(CV_8UC4), deep = pattern(CV_16UC3), grey = pattern(CV_8UC1);
  const cv::Mat a = read_image(t.write("a.png", encoded(".png", bgra)), true);
  CHECK(a.type() == CV_8UC4);
  CHECK(cv::norm(a, bgra, cv::NORM_INF) == 0);
  const cv::Mat d = read_image(t.write("d.png", encoded(".png", deep)), true);
  CHECK(d.type() == CV_16UC3);
  CHECK(cv::norm(d, deep, cv::NORM_INF) == 0);
  const cv::Mat g = read_image_gray(t.write("g.png", encoded(".png", grey)), true);
  CHECK(g.type() == CV_8UC1);
  CHECK(cv::norm(g, grey, cv::NORM_INF) == 0);
  CHECK(read_image(t.write("t.tiff", encoded(".tiff", bgra)), true).type() == CV_8UC4);
  CHECK(read_image(t.write("j.jpg", encoded(".jpg", pattern(CV_8UC3))), true).type() == CV_8UC3);
}

TEST_CASE("image reader: a CRC error, corrupt JPEG data and truncation are refused naming the file", "[image_io]") {
  TempDir t;
  std::vector<unsigned char> png = encoded(".png", pattern(CV_8UC3));
  const size_t idat = std::search(png.begin(), png.end(), std::begin("IDAT"), std::end("IDAT") - 1) - png.begin();
  png[idat + 4 + 10] ^= 0x01;  // one bit of the first IDAT chunk's data
  const std::string crc = t.write("crc.png", png);
  CHECK_THROWS_WITH(read_image(crc, true), crc + ": corrupt PNG image (CRC error in its IDAT chunk)");
  CHECK_THROWS_WITH(read_image_gray(crc, true), crc + ": corrupt PNG image (CRC error in its IDAT chunk)");

  std::vector<unsigned char> jpg = encoded(".jpg", pattern(CV_8UC3));
  std::vector<unsigned char> cut(jpg.begin(), jpg.begin() + jpg.size() / 2);
  const std::string truncated = t.write("cut.jpg", cut);
  CHECK_THROWS_WITH(read_image(truncated, true), Catch::StartsWith(truncated + ": truncated JPEG image"));
  cut.push_back(0xFF);
  cut.push_back(0xD9);  // the end marker after half the data: libjpeg's "premature end of data segment"
  const std::string corrupt = t.write("corrupt.jpg", cut);
  CHECK_THROWS_WITH(read_image_gray(corrupt, true),
                    Catch::StartsWith(corrupt + ": corrupt image (the decoder says: Corrupt JPEG data"));
  CHECK_THROWS_WITH(read_image(corrupt, false), Catch::StartsWith(corrupt + ": corrupt image"));
}

TEST_CASE("image check: the content hash is the bytes'", "[image_io]") {
  TempDir t;
  const std::vector<unsigned char> a = encoded(".png", pattern(CV_8UC1));
  const ImageFileInfo one = check_image_file(t.write("one.png", a)), two = check_image_file(t.write("two.png", a));
  CHECK(one.png);
  CHECK(one.content_hash == two.content_hash);
  std::vector<unsigned char> b = a;
  b.push_back(0);  // a byte after IEND: another file
  CHECK(check_image_file(t.write("three.png", b)).content_hash != one.content_hash);
}

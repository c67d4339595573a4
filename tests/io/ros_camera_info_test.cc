// ROS camera_info text: the keys camera_calibration_parsers reads, K and the 8 coefficients
// exactly as in the Calibration, numbers that YAML 1.1 reads as numbers, valid camera names.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <sstream>
#include <string>

#include "core/io/ros_camera_info.h"

using namespace decal;

namespace {

// The numbers of the "data: [...]" line after `key`.
std::vector<double> data_of(const std::string& text, const std::string& key) {
  const auto k = text.find("\n" + key + ":\n");
  REQUIRE(k != std::string::npos);
  const auto open = text.find("data: [", k), close = text.find(']', open);
  std::vector<double> v;
  std::stringstream ss(text.substr(open + 7, close - open - 7));
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    v.push_back(std::strtod(item.c_str(), &end));
    CHECK(*end == '\0');
    // YAML 1.1 (PyYAML) reads "1e-05" as a string: an exponent needs a '.' before it.
    if (item.find('e') != std::string::npos) CHECK(item.find('.') != std::string::npos);
  }
  return v;
}

}  // namespace

TEST_CASE("ros camera_info: keys, K and the coefficients round trip", "[ros]") {
  Calibration cal;
  cal.camera.image_width = 1280;
  cal.camera.image_height = 800;
  cal.camera.K = cv::Matx33d(512.25, 0.125, 640.1, 0, 511.75, 399.9, 0, 0, 1);
  cal.opencv8 = {1e-5, -0.25, 1.0 / 3, -2e-20, 0.1, 3e7, 0, -1};
  const std::string t = format_ros_camera_info(cal, "front-left.cam");
  for (const char* line : {"\nimage_width: 1280\n", "\nimage_height: 800\n", "\ncamera_name: front_left_cam\n",
                           "\ndistortion_model: rational_polynomial\n"})
    CHECK(t.find(line) != std::string::npos);
  const auto K = data_of(t, "camera_matrix");
  REQUIRE(K.size() == 9);
  for (int i = 0; i < 9; ++i) CHECK(K[i] == cal.camera.K.val[i]);
  CHECK(data_of(t, "distortion_coefficients") == cal.opencv8);
  CHECK(data_of(t, "rectification_matrix") == std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1});
  const auto P = data_of(t, "projection_matrix");
  CHECK(P == std::vector<double>{512.25, 0.125, 640.1, 0, 0, 511.75, 399.9, 0, 0, 0, 1, 0});
  CHECK(t.find("rows: 3\n  cols: 4\n") != std::string::npos);
  CHECK(t.find("rows: 1\n  cols: 8\n") != std::string::npos);
}

TEST_CASE("ros camera_info: camera names are made valid", "[ros]") {
  CHECK(ros_camera_name("left") == "left");
  CHECK(ros_camera_name("cam 3/a") == "cam_3_a");
  CHECK(ros_camera_name("3cam") == "camera_3cam");
  CHECK(ros_camera_name("") == "camera");
  CHECK(ros_camera_name("_x") == "camera__x");
}

TEST_CASE("ros camera_info: names YAML 1.1 reads as null or a boolean are quoted", "[ros]") {
  for (const char* word : {"null", "Null", "NULL", "yes", "No", "on", "OFF", "oFf", "true", "False", "y", "N"})
    CHECK(yaml11_string(word) == std::string("\"") + word + "\"");
  for (const char* text : {"", "~", "1e3", "0x1F", ".inf", "a: b", "#x", "-", "@a", "a b"})
    CHECK(yaml11_string(text) == std::string("\"") + text + "\"");
  CHECK(yaml11_string("say \"hi\"\\") == "\"say \\\"hi\\\"\\\\\"");
  CHECK(yaml11_string("a\nb") == "\"a\\x0ab\"");
  for (const char* plain : {"left", "camera_1e3", "nullable", "yes_cam", "Y2", "front_left_cam"})
    CHECK(yaml11_string(plain) == plain);
  Calibration cal;
  cal.camera.image_width = 64;
  cal.camera.image_height = 48;
  cal.camera.K = cv::Matx33d(50, 0, 32, 0, 50, 24, 0, 0, 1);
  cal.opencv8 = std::vector<double>(8, 0.0);
  CHECK(format_ros_camera_info(cal, "null").find("\ncamera_name: \"null\"\n") != std::string::npos);
  CHECK(format_ros_camera_info(cal, "1e3").find("\ncamera_name: camera_1e3\n") != std::string::npos);
}

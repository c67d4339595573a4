// Outputs of a kannala-brandt calibration: the YAML's fisheye_camera_matrix and
// fisheye_distortion_coefficients reproduce Calibration::project through cv::fisheye, and the ROS
// camera_info is ROS's `equidistant` model with D = [k1 k2 k3 k4].
#include <catch2/catch.hpp>

#include <random>
#include <sstream>

#include <opencv2/calib3d.hpp>

#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "core/io/ros_camera_info.h"

using namespace decal;

namespace {

Calibration fisheye_calibration() {
  Calibration c;
  c.camera.image_width = 1280;
  c.camera.image_height = 800;
  c.board_width = 8;
  c.board_height = 6;
  c.square_size = 24.4;
  c.length_unit = "mm";
  c.method = "zhang";
  c.camera.K = cv::Matx33d(558.4780749167, 0.37, 620.4585091979, 0, 560.5067506481, 381.9394136985, 0, 0, 1);
  c.camera.distortion = std::shared_ptr<DistortionModel>(
      make_distortion_model("kannala-brandt", {-0.00146, -0.00330, 0.00606, -0.00374}).release());
  c.opencv8 = std::vector<double>(8, 0.0);
  c.poses.push_back({cv::Vec3d(0.1, -0.2, 0.05), cv::Vec3d(-50, 20, 400)});
  c.per_view_rms = {0.25};
  c.image_names = {"a.png"};
  c.rms = 0.25;
  return c;
}

}  // namespace

TEST_CASE("fisheye outputs: cv::fisheye::projectPoints with the YAML's K and D is Calibration::project",
          "[io][kannala-brandt]") {
  const Calibration cal = fisheye_calibration();
  const std::string text = format_calibration_yaml(cal);
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Mat K, D;
  fs["fisheye_camera_matrix"] >> K;
  fs["fisheye_distortion_coefficients"] >> D;
  REQUIRE(K.size() == cv::Size(3, 3));
  REQUIRE(D.size() == cv::Size(4, 1));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<cv::Point3d> P;
  for (int i = 0; i < 300; ++i) P.push_back({2.5 * U(rng), 1.6 * U(rng), 0.3 + 0.7 * (U(rng) + 1)});  // to ~83 deg
  std::vector<cv::Point2d> q;
  cv::fisheye::projectPoints(P, q, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, K.at<double>(0, 1) / K.at<double>(0, 0));
  double worst = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const auto p = cal.project(P[i]);
    REQUIRE(p);
    worst = std::max(worst, cv::norm(*p - q[i]));
  }
  CHECK(worst < 1e-9);

  // other models write no fisheye keys
  Calibration other = fisheye_calibration();
  other.camera.distortion = std::shared_ptr<DistortionModel>(make_distortion_model("opencv8").release());
  CHECK(format_calibration_yaml(other).find("fisheye_") == std::string::npos);
}

TEST_CASE("fisheye outputs: ROS camera_info says equidistant with D = k1 k2 k3 k4", "[io][kannala-brandt][ros]") {
  const Calibration cal = fisheye_calibration();
  const std::string t = format_ros_camera_info(cal, "fish");
  CHECK(t.find("\ndistortion_model: equidistant\n") != std::string::npos);
  const auto k = t.find("\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n  data: [");
  REQUIRE(k != std::string::npos);
  std::stringstream ss(t.substr(t.find('[', k) + 1));
  std::vector<double> D(4);
  char sep;
  for (auto& d : D) ss >> d >> sep;
  CHECK(D == cal.camera.distortion->params());
}

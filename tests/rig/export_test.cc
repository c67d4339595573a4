// Rig exports on synthetic rigs with known cameras, each file loaded by its consumer's own
// reader (tests/rig/check_exports.py under /usr/bin/python3: mrcal, PyYAML, cv2):
// .cameramodel extrinsics = the rig's rt_cam_ref and accepted by mrcal's stereo functions;
// ROS R, P = cv2.stereoRectify's with P[0][3] = -fx' B in metres, whatever the camera order;
// Kalibr camchain T_cn_cnm1 in metres and each camera re-projected by Kalibr's formulas.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/io/cameramodel_io.h"
#include "core/io/ros_camera_info.h"
#include "core/rig/kalibr.h"
#include "core/rig/rectify.h"
#include "core/rig/rig_export.h"
#include "rig/synthetic_rig.h"
#include "support/temp_dir.h"

using namespace decal;
using namespace decal::test;
namespace fs = std::filesystem;

namespace {

using decal::testing::TempDir;

int run_checker(const char* mode, const fs::path& dir, const nlohmann::json& expected) {
  std::ofstream(dir / "expected.json") << expected.dump(1);
  const std::string cmd = std::string("/usr/bin/python3 ") + DECAL_SOURCE_DIR "/tests/rig/check_exports.py " + mode +
                          " " + dir.string() + " > " + (dir / "checker.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "checker.txt");
  INFO(std::string(std::istreambuf_iterator<char>(log), {}));
  CHECK(rc == 0);
  return rc;
}

std::vector<Observations> all_observations(const Rig& rig) {
  std::vector<Observations> obs;
  for (size_t k = 0; k < rig.cameras.size(); ++k) obs.push_back(rig_test_observations(rig, static_cast<int>(k)));
  return obs;
}

Rig opencv8_pair(double baseline = 120) {
  return rig_test_rig({rig_test_camera("opencv8", {-0.28, 0.09, 0.001, -0.0005, 0, 0, 0, 0}, 540),
                       rig_test_camera("opencv8", {-0.25, 0.07, -0.0008, 0.0003, 0, 0, 0, 0}, 545)},
                      baseline);
}

}  // namespace

TEST_CASE("rig export: .cameramodel extrinsics, loaded and rectified by mrcal", "[rig][export]") {
  const Rig rig = opencv8_pair();
  // single-camera text unchanged; the rig's pose only replaces the extrinsics line
  const Calibration& cal = rig.cameras[1].calibration;
  const std::string mono = format_cameramodel_opencv8(cal), posed = format_cameramodel_opencv8(cal, rig.cameras[1].cam_from_ref);
  CHECK(mono.find("'extrinsics': [ 0, 0, 0, 0, 0, 0 ],") != std::string::npos);
  CHECK(posed.find("'extrinsics': [ 0, 0, 0, 0, 0, 0 ],") == std::string::npos);
  const auto before_extrinsics = [](const std::string& s) { return s.substr(0, s.find("    # rt_cam_ref")); };
  CHECK(before_extrinsics(posed) == before_extrinsics(mono));
  CHECK(posed.find("'extrinsics': [ 0.01, -0.02, 0.014999999999999999, ") != std::string::npos);
  check_cameramodel_text(posed, "posed");

  TempDir dir;
  const auto paths = write_rig_cameramodels(dir.path.string(), rig, all_observations(rig));
  REQUIRE(paths.size() == 2);
  CHECK(fs::path(paths[1]).filename() == "camera-1.cameramodel");
  nlohmann::json expected;
  for (size_t k = 0; k < 2; ++k) {
    const Pose& p = rig.cameras[k].cam_from_ref;
    expected["cameras"].push_back({{"path", paths[k]},
                                   {"rt_cam_ref", {p.rvec[0], p.rvec[1], p.rvec[2], p.tvec[0], p.tvec[1], p.tvec[2]}},
                                   {"imagersize", {640, 480}}});
  }
  expected["baseline"] = cv::norm(pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref).T);
  run_checker("cameramodel", dir.path, expected);
}

TEST_CASE("rig export: ROS camera_info R and P are cv2.stereoRectify's, baseline in metres", "[rig][export]") {
  for (const bool fisheye : {false, true})
    for (const bool swapped : {false, true}) {
      INFO("fisheye " << fisheye << ", camera 0 right of camera 1 " << swapped);
      Rig rig = fisheye ? rig_test_rig({rig_test_camera("kannala-brandt", {0.02, -0.01, 0.003, -0.0005}, 300),
                                        rig_test_camera("kannala-brandt", {0.015, -0.008, 0.002, -0.0004}, 305)})
                        : opencv8_pair(swapped ? -120 : 120);
      if (fisheye && swapped) rig = rig_test_rig({rig.cameras[0].calibration, rig.cameras[1].calibration}, -120);
      TempDir dir;
      const auto paths = write_rig_ros_camera_info(dir.path.string(), rig, 0, 1);
      REQUIRE(paths.size() == 2);
      // cv2's pair: the left camera first
      const int left = swapped ? 1 : 0;
      const PairTransform t = pair_transform(rig.cameras[left].cam_from_ref, rig.cameras[1 - left].cam_from_ref);
      nlohmann::json expected;
      for (size_t k = 0; k < 2; ++k) expected["cameras"].push_back({{"path", paths[k]}, {"size", {640, 480}}});
      expected["left"] = left;
      expected["R"] = std::vector<double>(t.R.val, t.R.val + 9);
      expected["T_metres"] = {t.T[0] * 1e-3, t.T[1] * 1e-3, t.T[2] * 1e-3};
      run_checker("ros", dir.path, expected);
    }
}

TEST_CASE("rig export: ROS camera_info of a single camera is unchanged by the stereo option", "[rig][export]") {
  const Rig rig = opencv8_pair();
  const Calibration& cal = rig.cameras[0].calibration;
  CHECK(format_ros_camera_info(cal, "left") == format_ros_camera_info(cal, "left", std::nullopt));
  const auto stereo = ros_stereo_rectification(rig, 0, 1);
  const std::string t = format_ros_camera_info(rig.cameras[1].calibration, "right", stereo.second);
  CHECK(t.find("rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]") == std::string::npos);
  const double B_metres = 1e-3 * cv::norm(pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref).T);
  CHECK(B_metres == Approx(0.1200541).epsilon(1e-6));
  CHECK(stereo.second.P(0, 3) == Approx(-stereo.second.P(0, 0) * B_metres).epsilon(1e-12));
  CHECK(stereo.first.P(0, 3) == 0.0);
}

TEST_CASE("rig export: Kalibr camchain, exact models and a fitted one, re-projected by Kalibr's formulas", "[rig][export]") {
  // kannala-brandt, double-sphere, eucm, opencv8 k3..k6 = 0: exact; division (pixel domain): fitted
  Rig rig = rig_test_rig({rig_test_camera("kannala-brandt", {0.02, -0.01, 0.003, -0.0005}, 300),
                          rig_test_camera("double-sphere", {-0.18, 0.59}, 260), rig_test_camera("eucm", {0.55, 1.1}, 280),
                          rig_test_camera("opencv8", {-0.28, 0.09, 0.001, -0.0005, 0, 0, 0, 0}, 540),
                          rig_test_camera("division", {-0.08, 0.004}, 520, {640, 480}, DistortionModel::Domain::Pixel)},
                         60);
  const auto obs = all_observations(rig);
  TempDir dir;
  const std::string path = (dir.path / "camchain.yaml").string();
  const auto warnings = write_kalibr_camchain(path, rig, obs);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("camera 'cam4'") != std::string::npos);
  CHECK(warnings[0].find(" RMS ") != std::string::npos);

  const auto cams = kalibr_cameras(rig, obs);
  const char* models[5][2] = {{"pinhole", "equidistant"}, {"ds", "none"}, {"eucm", "none"}, {"pinhole", "radtan"}, {"pinhole", ""}};
  nlohmann::json expected;
  expected["path"] = path;
  for (size_t i = 0; i < 5; ++i) {
    const Calibration& cal = rig.cameras[i].calibration;
    nlohmann::json c;
    c["camera_model"] = models[i][0];
    c["distortion_model"] = i == 4 ? cams[4].distortion_model : models[i][1];
    c["resolution"] = {640, 480};
    CHECK(cams[i].exact == (i < 4));
    if (i > 0) {
      const PairTransform t = pair_transform(rig.cameras[i - 1].cam_from_ref, rig.cameras[i].cam_from_ref);
      c["T_cn_cnm1"] = {{t.R(0, 0), t.R(0, 1), t.R(0, 2), t.T[0] * 1e-3},
                        {t.R(1, 0), t.R(1, 1), t.R(1, 2), t.T[1] * 1e-3},
                        {t.R(2, 0), t.R(2, 1), t.R(2, 2), t.T[2] * 1e-3},
                        {0.0, 0.0, 0.0, 1.0}};
    }
    // decal's projection of rays over the observed corners' span (the fit's region)
    for (const View& v : obs[i].views)
      for (size_t j = 0; j < v.points.size(); j += 3) {
        if (!v.present(static_cast<int>(j))) continue;
        const auto X = cal.unproject_ray(v.points[j]);
        REQUIRE(X);
        const auto q = cal.project(cv::Point3d((*X)[0], (*X)[1], (*X)[2]));
        REQUIRE(q);
        c["points"].push_back({(*X)[0], (*X)[1], (*X)[2]});
        c["pixels"].push_back({q->x, q->y});
      }
    // exact: the same numbers through another implementation (1e-9 px); fitted: within its stated max
    c["tolerance_px"] = i < 4 ? 1e-9 : cams[4].fit_max_px * (1 + 1e-9);
    expected["cameras"].push_back(c);
  }
  CHECK(cams[4].fit_max_px > 0);
  CHECK(cams[4].fit_max_px < 0.5);
  run_checker("kalibr", dir.path, expected);
}

TEST_CASE("rig export: Kalibr refuses a fit beyond max_fit_px and writes nothing", "[rig][export]") {
  Rig rig = rig_test_rig({rig_test_camera("opencv8", {-0.28, 0.09, 0, 0, 0, 0, 0, 0}, 540),
                          rig_test_camera("division", {-0.3, 0.05, -0.01}, 400, {640, 480}, DistortionModel::Domain::Pixel)});
  const auto obs = all_observations(rig);
  TempDir dir;
  const std::string path = (dir.path / "camchain.yaml").string();
  KalibrExportOptions strict;
  strict.max_fit_px = 1e-6;
  CHECK_THROWS_AS(write_kalibr_camchain(path, rig, obs, strict), InputError);
  CHECK_THROWS_WITH(write_kalibr_camchain(path, rig, obs, strict), Catch::Contains("camera 'cam1'") && Catch::Contains("refused"));
  CHECK_FALSE(fs::exists(path));
  // skew: exact models become fits
  rig.cameras[0].calibration.camera.K(0, 1) = 0.5;
  std::string why;
  CHECK_FALSE(exact_kalibr_camera(rig.cameras[0].calibration, &why));
  CHECK(why.find("skew") != std::string::npos);
  // opencv8 with k3: no radtan
  rig.cameras[0].calibration.camera.K(0, 1) = 0;
  rig.cameras[0].calibration.camera.distortion->set_params({-0.28, 0.09, 0, 0, 0.01, 0, 0, 0});
  CHECK_FALSE(exact_kalibr_camera(rig.cameras[0].calibration, &why));
  CHECK(why.find("k3..k6") != std::string::npos);
}

#include "core/rig/rig_export.h"

#include <cctype>
#include <cstring>
#include <filesystem>

#include "core/board.h"
#include "core/error.h"
#include "core/calibrate/cameramodel_export.h"
#include "core/io/cameramodel_io.h"
#include "core/rig/rectify.h"

namespace decal {
namespace {

void check_camera(const Rig& rig, int i, const char* what) {
  if (i < 0 || i >= static_cast<int>(rig.cameras.size()))
    throw InputError(std::string(what) + ": no camera " + std::to_string(i) + " in a rig of " +
                     std::to_string(rig.cameras.size()));
}

RosRectification in_metres(const cv::Matx33d& R, const cv::Matx34d& P, double to_metres) {
  RosRectification r;
  r.R = R;
  r.P = P;
  for (int row = 0; row < 3; ++row) r.P(row, 3) *= to_metres;
  return r;
}

// A ROS camera name from the rig camera's name: its glob or folder without the wildcards, the
// extension and the folders ('left*.jpg' -> left, 'cams/right/' -> right), else camN.
std::string ros_name(const RigCamera& cam, size_t i) {
  std::string text = cam.name;
  while (!text.empty() && text.back() == '/') text.pop_back();
  text = std::filesystem::path(text).filename().string();
  if (const size_t dot = text.rfind('.'); dot != std::string::npos && dot > 0) text.resize(dot);
  std::string kept;
  for (char c : text)
    if (!std::strchr("*?[]", c)) kept += c;
  while (!kept.empty() && !std::isalnum(static_cast<unsigned char>(kept.back()))) kept.pop_back();
  return ros_camera_name(kept.empty() ? "cam" + std::to_string(i) : kept);
}

}  // namespace

std::vector<std::string> rig_camera_files(const std::string& dir, size_t n, const char* ext) {
  std::vector<std::string> paths;
  for (size_t i = 0; i < n; ++i) paths.push_back((std::filesystem::path(dir) / ("camera-" + std::to_string(i) + ext)).string());
  return paths;
}

std::vector<std::string> write_rig_cameramodels(const std::string& dir, const Rig& rig,
                                                const std::vector<Observations>& obs) {
  if (obs.size() != rig.cameras.size())
    throw InputError("cameramodel export: " + std::to_string(obs.size()) + " corner sets for " +
                     std::to_string(rig.cameras.size()) + " cameras");
  const std::vector<std::string> paths = rig_camera_files(dir, rig.cameras.size(), ".cameramodel");
  for (size_t i = 0; i < rig.cameras.size(); ++i)
    write_cameramodel(paths[i], rig.cameras[i].calibration, obs[i], rig.cameras[i].cam_from_ref);
  return paths;
}

std::pair<RosRectification, RosRectification> ros_stereo_rectification(const Rig& rig, int a, int b) {
  check_camera(rig, a, "ROS camera_info");
  check_camera(rig, b, "ROS camera_info");
  if (a == b) throw InputError("ROS camera_info: a stereo pair needs two cameras");
  const Calibration &ca = rig.cameras[a].calibration, &cb = rig.cameras[b].calibration;
  const double to_metres = metres_per_unit(rig.cameras[rig.reference].calibration.length_unit);
  const Rectification r = rectify_pinhole(ca, cb, pair_transform(rig.cameras[a].cam_from_ref, rig.cameras[b].cam_from_ref), -1.0);
  if (!(r.P[1](0, 3) > 0)) return {in_metres(r.R[0], r.P[0], to_metres), in_metres(r.R[1], r.P[1], to_metres)};
  // b is the left camera: rectify as (b, a) so that the right one, a, has -fx' B.
  const Rectification s = rectify_pinhole(cb, ca, pair_transform(rig.cameras[b].cam_from_ref, rig.cameras[a].cam_from_ref), -1.0);
  return {in_metres(s.R[1], s.P[1], to_metres), in_metres(s.R[0], s.P[0], to_metres)};
}

std::vector<std::string> write_rig_ros_camera_info(const std::string& dir, const Rig& rig, int a, int b) {
  const auto stereo = ros_stereo_rectification(rig, a, b);
  const std::vector<std::string> paths = rig_camera_files(dir, rig.cameras.size(), ".yaml");
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    std::optional<RosRectification> rect;
    if (static_cast<int>(i) == a) rect = stereo.first;
    if (static_cast<int>(i) == b) rect = stereo.second;
    write_ros_camera_info(paths[i], rig.cameras[i].calibration, ros_name(rig.cameras[i], i), rect);
  }
  return paths;
}

}  // namespace decal

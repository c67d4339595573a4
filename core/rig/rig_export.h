// Per-camera exports of a rig, each loadable by its consumer's own tool:
//   - mrcal .cameramodel per camera (core/io/cameramodel_io.h) with its extrinsics rt_cam_ref =
//     cam_from_ref (mrcal's convention: x_cam = R(r) x_ref + t, the reference camera at the
//     identity, t in the board's length unit as mrcal's --object-spacing gives it);
//     files DIR/camera-N.cameramodel as mrcal-calibrate-cameras names them;
//   - ROS camera_info per camera (core/io/ros_camera_info.h), DIR/camera-N.yaml, camera_name the
//     camera's name without wildcards, folders and extension ('left*.jpg' -> left): the stereo
//     pair's two cameras with the pin-hole rectification of core/rig/rectify.h (alpha -1:
//     OpenCV's default scaling, as the rig YAML's P1 P2), R = that camera's rectification rotation, P = its rectified projection with
//     its translation in metres, so that the right camera has P[0][3] = -fx' B < 0: the pair is
//     taken left then right whatever the rig's order (the camera whose centre is further along
//     the rectified x axis is the right one). Other cameras: monocular (R = I, P = [K | 0]).
// Every file goes through write_file_atomic (one OutputTransaction when the caller opened one).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/io/ros_camera_info.h"
#include "core/observations.h"
#include "core/rig/rig.h"

namespace decal {

// DIR/camera-N.EXT for N = 0 .. n-1 (EXT ".cameramodel" or ".yaml"): the files written below.
std::vector<std::string> rig_camera_files(const std::string& dir, size_t n, const char* ext);

// Writes DIR/camera-N.cameramodel for every camera (obs[N]: its corners); returns the paths.
std::vector<std::string> write_rig_cameramodels(const std::string& dir, const Rig& rig,
                                                const std::vector<Observations>& obs);

// The ROS stereo R and P (metres) of cameras a and b, in that order (see above).
std::pair<RosRectification, RosRectification> ros_stereo_rectification(const Rig& rig, int a, int b);

// Writes DIR/camera-N.yaml for every camera, the pair (a, b) rectified; returns the paths.
std::vector<std::string> write_rig_ros_camera_info(const std::string& dir, const Rig& rig, int a = 0, int b = 1);

}  // namespace decal

// A calibrated rig: several cameras, each with its own intrinsics, their poses relative to a
// reference camera, and the frames (instants) at which one board was seen by some of them.
//
// Extrinsics: cameras[i].cam_from_ref maps points from the reference camera's coordinates into
// camera i's,
//   X_i = R(rvec_i) X_ref + t_i      (t in the board's length unit)
// which is OpenCV stereoCalibrate's (R, T) for the pair (reference, i) and mrcal's rt_cam_ref
// when the reference is mrcal's reference frame. The reference camera holds the identity.
// Frames: ref_from_board[f] maps board points into the reference camera at frame f, so camera
// i sees board point P at frame f as X_i = cam_from_ref_i (ref_from_board_f P).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"
#include "core/types.h"

namespace decal {

struct RigCamera {
  std::string name;          // as given (glob, folder) or "camN"
  // The camera's intrinsics, image size and its per-view figures over the frames it sees
  // (calibration.poses are its own cam_from_board, consistent with the rig's poses).
  Calibration calibration;
  Pose cam_from_ref;         // identity for the reference camera
  // 1-sigma of the extrinsics from the joint least squares: rotation (deg, worst axis) and
  // translation (board unit, norm), when computed.
  std::optional<cv::Vec2d> extrinsics_sigma;
  std::vector<int> frames;   // indices into Rig::frame_ids this camera sees, ascending
};

struct Rig {
  std::vector<RigCamera> cameras;
  int reference = 0;                   // index into cameras
  std::vector<std::string> frame_ids;  // the instants (mrcal's frame numbers as text)
  std::vector<Pose> ref_from_board;    // per frame
  double rms = 0;                      // over every camera's used corners, px
  std::optional<double> test_epipolar_rms_px;  // held-out epipolar error, when test frames were given
};

}  // namespace decal

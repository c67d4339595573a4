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
  bool intrinsics_fixed = false;  // --fix-intrinsics: loaded, not solved
  double rms = 0;            // reprojection RMS of its used corners in the joint solve, px
  int outliers = 0;          // corners the joint solve rejected
};

struct Rig {
  std::vector<RigCamera> cameras;
  int reference = 0;                   // index into cameras
  std::vector<std::string> frame_ids;  // the instants (mrcal's frame numbers as text)
  std::vector<Pose> ref_from_board;    // per frame
  double rms = 0;                      // over every camera's used corners, px
  std::optional<double> test_epipolar_rms_px;  // held-out epipolar error, when test frames were given
  // Per frame: reprojection RMS over every camera's used corners of it (px).
  std::vector<double> frame_rms;
  // --cross-validate: the rigs of the even and the odd frames (by position), each scored on
  // the other half's frames, and how far apart the two rigs are (camera furthest apart).
  struct CrossValidation {
    double even_on_odd_epipolar_px = 0, odd_on_even_epipolar_px = 0;
    double rotation_deg = 0;  // angle of R_even R_odd^T
    double translation = 0;   // |t_even - t_odd|, board unit
  };
  std::optional<CrossValidation> cross_validation;
  int iterations = 0;        // of the joint least squares
  double seconds = 0;        // wall time of the whole rig calibration

  // |t| of camera i relative to the reference (board unit).
  double baseline(int i) const { return cv::norm(cameras[i].cam_from_ref.tvec); }
};

}  // namespace decal

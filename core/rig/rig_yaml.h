// The rig YAML of "decal calibrate --camera ... -o RIG.yaml" (cv::FileStorage):
//   rig_cameras, reference, length_unit, rms, frames (ids), frame_rms,
//   cam0, cam1, ...: name, image_width, image_height, camera_matrix,
//       distortion_coefficients (OpenCV k1 k2 p1 p2 k3 k4 k5 k6, as the single-camera YAML) and
//       opencv_fit_rms_px / _max_px (how closely they follow the native model),
//       distortion_model, R, T (X_cam = R X_ref + T, board unit), baseline, rms, outliers,
//       views, intrinsics_fixed, extrinsics_sigma (rotation deg, translation) when computed;
//   for a pair (the reference first, the other second) also OpenCV's stereo sample keys:
//       M1 D1 M2 D2 (camera matrices and coefficients), R, T (second from first), E = [T]x R,
//       F = K2^-T E K1^-1, and cv::stereoRectify's R1 R2 P1 P2 Q on the OpenCV-8 equivalents
//       (skew dropped, as OpenCV reads camera_matrix), at the reference camera's image size;
//   test_epipolar_rms_px (--test-corners), cross_validation (--cross-validate).
#pragma once
#include <string>

#include "core/rig/rig.h"

namespace decal {

std::string format_rig_yaml(const Rig& rig);
// format + write_file_atomic
void write_rig_yaml(const std::string& path, const Rig& rig);

// OpenCV's stereo rectification of a pair (the reference and camera `other`).
struct StereoRectification {
  cv::Matx33d R1, R2;
  cv::Matx34d P1, P2;
  cv::Matx44d Q;
};
StereoRectification rectify_pair(const Rig& rig, int other);

}  // namespace decal

// decal's Calibration as a ROS camera_info YAML file, the format of
// camera_calibration_parsers (what ROS's camera_info_manager loads and the ROS calibrator
// writes): image_width, image_height, camera_name, camera_matrix, distortion_model,
// distortion_coefficients, rectification_matrix, projection_matrix; matrices as
// {rows, cols, data: [row-major]}.
//
// - distortion_model equidistant with D = k1 k2 k3 k4 when the native model is cv::fisheye's
//   law (kannala-brandt: exact); else rational_polynomial with the 8 coefficients k1 k2 p1 p2
//   k3 k4 k5 k6 of the YAML's distortion_coefficients (OpenCV's rational model fitted to
//   decal's native model; a comment line gives the fit's RMS and maximum).
// - rectification_matrix the identity, projection_matrix [K | 0] (a monocular camera, as
//   ROS's CameraInfo message describes it).
// - Numbers with 17 significant digits (exact round trip), always with a '.' before an
//   exponent so that YAML 1.1 parsers (PyYAML) read them as numbers, not strings.
#pragma once
#include <string>

#include "core/camera/calibration.h"

namespace decal {

// A valid ROS camera name from any text (ROS wants [A-Za-z][A-Za-z0-9_]*): other
// characters become '_', "camera_" goes first when the text does not start with a letter,
// and an empty text gives "camera".
std::string ros_camera_name(const std::string& text);

// The text of the camera_info file.
std::string format_ros_camera_info(const Calibration& cal, const std::string& camera_name);

// format + write_file_atomic. Throws InputError naming `path` when it cannot be written.
void write_ros_camera_info(const std::string& path, const Calibration& cal, const std::string& camera_name);

}  // namespace decal

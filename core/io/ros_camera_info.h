// decal's Calibration as a ROS camera_info YAML file, the format of
// camera_calibration_parsers (what ROS's camera_info_manager loads and the ROS calibrator
// writes): image_width, image_height, camera_name, camera_matrix, distortion_model,
// distortion_coefficients, rectification_matrix, projection_matrix; matrices as
// {rows, cols, data: [row-major]}.
//
// - distortion_model equidistant with D = k1 k2 k3 k4 when the native model is cv::fisheye's
//   law (kannala-brandt: exact); else rational_polynomial with the 8 coefficients k1 k2 p1 p2
//   k3 k4 k5 k6 of the YAML's distortion_coefficients (OpenCV's rational model fitted to
//   decal's native model; a comment line gives the fit's RMS and maximum); or, as the caller
//   chooses (RosDistortion), equidistant fitted (its own K, D and error in the comment line).
// - rectification_matrix the identity, projection_matrix [K | 0] (a monocular camera, as
//   ROS's CameraInfo message describes it); for a camera of a stereo pair, the pair's
//   rectification R (this camera's frame -> the rectified frame) and rectified projection P,
//   whose P[0][3] = -fx' B for the second camera (B in metres), as ROS's stereo_image_proc reads them.
// - Numbers with 17 significant digits (exact round trip), always with a '.' before an
//   exponent so that YAML 1.1 parsers (PyYAML) read them as numbers, not strings.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/camera/calibration.h"

namespace decal {

// A valid ROS camera name from any text (ROS wants [A-Za-z][A-Za-z0-9_]*): other
// characters become '_', "camera_" goes first when the text does not start with a letter,
// and an empty text gives "camera".
std::string ros_camera_name(const std::string& text);

// A stereo camera's rectification_matrix and projection_matrix (P's translation in metres).
struct RosRectification {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Matx34d P;
};

// The distortion written, when chosen by the caller (core/calibrate/export_fit.h): its model
// ("rational_polynomial" | "equidistant"), camera_matrix K (and P's K), D, and its error as
// image_geometry reads it (px), stated in the comment line.
struct RosDistortion {
  std::string model;
  cv::Matx33d K;
  std::vector<double> D;
  bool exact = false;
  double rms_px = 0, max_px = 0;
};

// The text of the camera_info file; `stereo` replaces the monocular R and P. Without
// `distortion`: equidistant when exact, else rational_polynomial (above).
std::string format_ros_camera_info(const Calibration& cal, const std::string& camera_name,
                                   const std::optional<RosRectification>& stereo = std::nullopt,
                                   const std::optional<RosDistortion>& distortion = std::nullopt);

// format + write_file_atomic. Throws InputError naming `path` when it cannot be written.
void write_ros_camera_info(const std::string& path, const Calibration& cal, const std::string& camera_name,
                           const std::optional<RosRectification>& stereo = std::nullopt,
                           const std::optional<RosDistortion>& distortion = std::nullopt);

// `text` as a YAML 1.1 scalar that every reader loads as that string: plain when it is a
// letter then letters, digits and '_' and not a word YAML 1.1 reads as null or a boolean
// (null ~ yes no on off true false y n, in any case); else double-quoted ('"', '\\' and
// control characters escaped).
std::string yaml11_string(const std::string& text);

// %.17g with a '.' in the mantissa ("1e-05" is a string to YAML 1.1, "1.0e-05" a float), no "-0".
std::string yaml11_number(double v);

}  // namespace decal

#include "core/io/ros_camera_info.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.h"
#include "core/io/atomic_file.h"

namespace decal {

std::string yaml11_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v == 0 ? 0.0 : v);  // no "-0"
  std::string s = buf;
  const auto e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

namespace {

std::string number(double v) { return yaml11_number(v); }

std::string matrix(const char* key, int rows, int cols, const std::vector<double>& data) {
  std::string s = std::string(key) + ":\n  rows: " + std::to_string(rows) + "\n  cols: " + std::to_string(cols) +
                  "\n  data: [";
  for (size_t i = 0; i < data.size(); ++i) s += (i ? ", " : "") + number(data[i]);
  return s + "]\n";
}

}  // namespace

std::string yaml11_string(const std::string& text) {
  static const char* const kOtherTypes[] = {"null", "~", "yes", "no", "on", "off", "true", "false", "y", "n"};
  bool plain = !text.empty() && std::isalpha(static_cast<unsigned char>(text[0]));
  for (char c : text) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  std::string lower;
  for (char c : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* word : kOtherTypes) plain = plain && lower != word;
  if (plain) return text;
  std::string quoted = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      quoted += '\\';
      quoted += c;
    } else if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", u);
      quoted += hex;
    } else {
      quoted += c;
    }
  }
  return quoted + "\"";
}

std::string ros_camera_name(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  if (s.empty()) return "camera";
  if (!std::isalpha(static_cast<unsigned char>(s[0]))) s = "camera_" + s;
  return s;
}

std::string format_ros_camera_info(const Calibration& cal, const std::string& camera_name,
                                   const std::optional<RosRectification>& stereo,
                                   const std::optional<RosDistortion>& distortion) {
  const bool fitted_fisheye = distortion && distortion->model == "equidistant" && !distortion->exact;
  const cv::Matx33d& K = fitted_fisheye ? distortion->K : cal.camera.K;
  char fit[200];
  std::snprintf(fit, sizeof fit,
                "# distortion_coefficients: OpenCV's rational model fitted to decal's %s model "
                "(fit RMS %.3g px, max %.3g px)\n",
                cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none", cal.opencv_fit_rms_px, cal.opencv_fit_max_px);
  std::string s = "# ROS camera_info written by decal " DECAL_VERSION "\n";
  s += "image_width: " + std::to_string(cal.camera.image_width) + "\n";
  s += "image_height: " + std::to_string(cal.camera.image_height) + "\n";
  s += "camera_name: " + yaml11_string(ros_camera_name(camera_name)) + "\n";
  s += matrix("camera_matrix", 3, 3, {K(0, 0), K(0, 1), K(0, 2), K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2)});
  const auto fisheye = cal.camera.distortion ? cal.camera.distortion->fisheye_equivalent() : std::nullopt;
  if (fitted_fisheye) {
    // cv::fisheye's law fitted to the native model: its K is camera_matrix (and P's).
    char line[240];
    std::snprintf(line, sizeof line,
                  "# distortion_coefficients: cv::fisheye's law k1 k2 k3 k4 fitted to decal's %s model (as "
                  "image_geometry reads it: RMS %.3g px, max %.3g px)\n",
                  cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none", distortion->rms_px,
                  distortion->max_px);
    s += "distortion_model: equidistant\n";
    s += line;
    s += matrix("distortion_coefficients", 1, static_cast<int>(distortion->D.size()), distortion->D);
  } else if (fisheye) {
    // ROS's equidistant model is cv::fisheye's law, D = [k1 k2 k3 k4]: the native model exactly.
    const std::vector<double>& D = *fisheye;
    s += "distortion_model: equidistant\n";
    s += "# distortion_coefficients: decal's " + cal.camera.distortion->name() + " model k1 k2 k3 k4 (exact)\n";
    s += matrix("distortion_coefficients", 1, static_cast<int>(D.size()), D);
  } else {
    s += "distortion_model: rational_polynomial\n";
    s += fit;
    s += matrix("distortion_coefficients", 1, static_cast<int>(cal.opencv8.size()), cal.opencv8);
  }
  if (stereo) {
    const cv::Matx33d& R = stereo->R;
    const cv::Matx34d& P = stereo->P;
    for (double v : R.val)
      if (!std::isfinite(v)) throw NumericalError("ROS camera_info: non-finite rectification_matrix");
    for (double v : P.val)
      if (!std::isfinite(v)) throw NumericalError("ROS camera_info: non-finite projection_matrix");
    s += "# rectification_matrix, projection_matrix: the stereo pair's rectification (P translation in metres)\n";
    s += matrix("rectification_matrix", 3, 3, std::vector<double>(R.val, R.val + 9));
    s += matrix("projection_matrix", 3, 4, std::vector<double>(P.val, P.val + 12));
    return s;
  }
  s += matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  s += matrix("projection_matrix", 3, 4,
              {K(0, 0), K(0, 1), K(0, 2), 0, K(1, 0), K(1, 1), K(1, 2), 0, K(2, 0), K(2, 1), K(2, 2), 0});
  return s;
}

void write_ros_camera_info(const std::string& path, const Calibration& cal, const std::string& camera_name,
                           const std::optional<RosRectification>& stereo,
                           const std::optional<RosDistortion>& distortion) {
  write_file_atomic(path, format_ros_camera_info(cal, camera_name, stereo, distortion));
}

}  // namespace decal

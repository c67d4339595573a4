// How closely each export of a calibration follows its native model, over the observed region
// (the samples of core/calibrate/opencv_fit.h: pixel q and its ray x = X/Z through the native
// model; the region past 90 degrees has no such ray and no export of a pin-hole law holds it).
//
// ROS camera_info as ROS's image_geometry reads it: unrectifyPoint is cv::projectPoints
// (rational_polynomial) or cv::fisheye::projectPoints (equidistant) of x with the file's K and
// D, rectifyPoint is cv::undistortPoints (5 iterations) or cv::fisheye::undistortPoints
// (10 iterations) of q. Per sample the error is the larger of |project(x) - q| and
// |native_project(undistort(q)) - q| (px; the latter measured where the native model puts the
// rectified ray); reported are RMS and max over the samples. Written: equidistant with the
// native K and k1..k4 when the native model is cv::fisheye's law (kannala-brandt, exact);
// else rational_polynomial with the YAML's 8 coefficients, unless those are a fit (not an
// exact copy) and the YAML's fisheye fit (core/calibrate/fisheye_fit.h) reads back with a
// smaller max error: then equidistant with the fisheye fit's K and D.
//
// An export "misleads" when its max error exceeds kExportNoiseFactor x the calibration's RMS:
// the user then gets one stderr line naming what holds the lens exactly or better.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/calibrate/cameramodel_export.h"
#include "core/calibrate/consumers.h"
#include "core/calibrate/opencv_fit.h"
#include "core/camera/calibration.h"
#include "core/io/ros_camera_info.h"
#include "core/observations.h"

namespace decal {

inline constexpr double kExportNoiseFactor = 2.0;

// The ROS camera_info's distortion to write (core/io/ros_camera_info.h) and its error.
RosDistortion ros_distortion(const Calibration& cal, const Observations& obs);

// image_geometry's error (above) of K, D read as `model` over `samples`: {rms, max} px.
struct ReadBackError {
  double rms_px = 0, max_px = 0;
};
ReadBackError ros_read_back_error(const Calibration& cal, const std::string& model, const cv::Matx33d& K,
                                  const std::vector<double>& D, const std::vector<FitSample>& samples);

// One export's fit, for calibrate's summary, its warnings and --max-export-error.
struct ExportFit {
  Consumer consumer;
  std::string what;         // "camera_matrix/distortion_coefficients", "ROS camera_info", ...
  std::string law;          // what holds it: "OpenCV's rational model", "equidistant", "LENSMODEL_OPENCV8", ...
  bool exact = false;       // a copy of the native parameters
  double rms_px = 0, max_px = 0;
  std::string alternative;  // what holds the lens exactly or better, for the warning
};

// The exports written: the YAML's OpenCV keys always, its fisheye keys when there, the ROS
// camera_info and the .cameramodel when given.
std::vector<ExportFit> export_fits(const Calibration& cal, const std::optional<RosDistortion>& ros,
                                   const std::optional<CameramodelExport>& cameramodel);

// Whether an export's figures are worth a line: a fit, or a copy that still errs (dropped skew,
// an undistortion that does not converge) by more than 0.001 px.
bool export_worth_stating(const ExportFit& fit);
// Whether it is worse than the corners' residuals: max_px > kExportNoiseFactor x cal.rms.
bool export_misleads(const ExportFit& fit, const Calibration& cal);

// "export ROS camera_info (rational_polynomial fit of division, as image_geometry reads it): RMS 2.7 px, max 21 px over the observed region"
std::string export_fit_line(const ExportFit& fit);
// The stderr warning (without "decal: warning: ").
std::string export_fit_warning(const ExportFit& fit, const Calibration& cal);

}  // namespace decal

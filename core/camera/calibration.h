// The result of a calibration: the camera (K, the native distortion model and the image size;
// core/camera/camera.h has its projection), the camera in OpenCV's models, the views' poses and
// per-view figures, and the output figures (CalibrationFigures, core/camera/figures.h), as
// written to the YAML (README, "Output YAML"). A board point projects through the view's pose
// (board -> camera), then through the camera.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/board_warp.h"
#include "core/camera/figures.h"
#include "core/camera/camera.h"
#include "core/camera/model.h"
#include "core/observations.h"
#include "core/types.h"

namespace decal {

// The figures are a base, not a member, so that they keep their names (cal.imager_coverage)
// for the code that computes and reads them.
struct Calibration : CalibrationFigures {
  // Inputs echoed into the file (the image size is the camera's)
  int board_width = 0, board_height = 0;
  double square_size = 0;          // board spacing in length_unit (0 if from a points file)
  std::string length_unit = "mm";
  std::string method;              // "decoupled" | "zhang"
  std::string calibration_time;    // local time text; the only non-deterministic key

  // K, the native distortion model (may be null = none) and the image size
  Camera camera;

  // cv::fisheye's K (no skew) and D = k1 k2 k3 k4 for the lens (core/calibrate/fisheye_fit.h)
  struct FisheyeFit {
    cv::Matx33d K = cv::Matx33d::eye();
    std::vector<double> D = std::vector<double>(4, 0.0);
    double rms_px = 0, max_px = 0;  // over the observed region
    bool exact = false;             // the native model's own (kannala-brandt), not fitted
  };
  std::optional<FisheyeFit> fisheye_fit;

  // OpenCV's 8-coefficient model (k1 k2 p1 p2 k3 k4 k5 k6) fitted to the native one
  // (its fit errors are figures)
  std::vector<double> opencv8 = std::vector<double>(8, 0.0);

  // Per view
  std::vector<std::string> image_names;
  std::vector<Pose> poses;
  std::vector<double> per_view_rms;
  std::vector<int> per_view_outliers;   // corners rejected as outliers per view (may be empty)
  std::vector<std::string> warnings;    // of the final solve, for the caller to show

  // Weights of the corners the final fit used, per view and board corner (0 = left out:
  // missing, outlier, or not placeable); filled by fill_reprojection_stats.
  std::vector<std::vector<double>> used_weights;

  // The camera's (core/camera/camera.h).
  std::optional<cv::Point2d> project(const cv::Point3d& X_cam) const { return camera.project(X_cam); }
  std::optional<cv::Point2d> unproject(const cv::Point2d& q) const { return camera.unproject_to_plane(q); }
  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& q) const { return camera.unproject(q); }
  // Project board point through view pose.
  std::optional<cv::Point2d> project_board(const Pose& pose, const cv::Point3d& P) const;
  // project_board of every point, one rotation matrix for all.
  std::vector<std::optional<cv::Point2d>> project_board_points(const Pose& pose,
                                                               const std::vector<cv::Point3d>& P) const;
};

// Per-view and overall RMS of the unweighted 2-D reprojection residuals over the present
// corners of `obs` (avg_reprojection_error = sqrt(sum |e|^2 / N); paper 1 eq. 36).
// Throws NumericalError naming the view when a corner does not project.
void fill_reprojection_stats(Calibration& cal, const Board& board, const Observations& obs);

// Copies the inputs the YAML echoes (image size, board size, spacing, unit) into `cal`.
void echo_inputs(Calibration& cal, const Board& board, cv::Size image_size);

// Local time as OpenCV's calibration sample writes it ("Sun Dec 13 14:30:00 2026").
std::string local_time_text();

}  // namespace decal

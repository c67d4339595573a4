// The result of a calibration: the camera (K, the native distortion model and the image size;
// core/camera/camera.h has its projection), the views' poses and the fit figures, as written to
// the YAML (README, "Output YAML"). A board point projects through the view's pose (board ->
// camera), then through the camera.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/board_warp.h"
#include "core/camera/camera.h"
#include "core/camera/model.h"
#include "core/observations.h"
#include "core/types.h"

namespace decal {

struct Calibration {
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
  std::vector<double> opencv8 = std::vector<double>(8, 0.0);
  double opencv_fit_rms_px = 0, opencv_fit_max_px = 0;

  // Per view
  std::vector<std::string> image_names;
  std::vector<Pose> poses;
  // The board's bow (--board-warp; flat otherwise): project_board applies it.
  BoardWarp board_warp;
  bool board_warp_refined = false;
  // 1-sigma uncertainty of fx, fy, cx, cy from the final least squares (px), when it ran.
  std::optional<cv::Vec4d> sigma_fxfycxcy;
  std::vector<double> per_view_rms;
  std::vector<int> per_view_outliers;   // corners rejected as outliers per view (may be empty)
  std::vector<std::string> warnings;    // of the final solve, for the caller to show

  double rms = 0;                       // sqrt(sum |e|^2 / N) over all used corners
  int used_points = 0;
  // Held-out reprojection of test corners (core/calibrate/heldout.h), when given: RMS over
  // the corners within the outlier threshold, over all of them, and how many were beyond it.
  std::optional<double> test_rms, test_rms_all;
  std::optional<int> test_outliers;
  // --cross-validate (core/calibrate/cross_validate.h): the even and odd views' models.
  struct CrossValidation {
    double halves_diff_rms_px = 0, halves_diff_max_px = 0;  // over the observed region, after the implied rotation
    double heldout_rms_px = 0;  // each half's model on the other half's corners, combined
  };
  std::optional<CrossValidation> cross_validation;
  std::optional<CorrectionStats> correction;
  int iterations = 0;                   // of the final optimiser
  double seconds = 0;                   // wall time of the calibration
  // Weights of the corners the final fit used, per view and board corner (0 = left out:
  // missing, outlier, or not placeable); filled by fill_reprojection_stats.
  std::vector<std::vector<double>> used_weights;
  // Projection uncertainty and coverage (core/calibrate/uncertainty.h, coverage.h), when computed.
  struct UncertaintyMap {
    int nx = 0, ny = 0;                   // grid point (i, j) is pixel (i (W-1)/(nx-1), j (H-1)/(ny-1))
    std::vector<double> sigma_px;         // worst-direction 1-sigma, row-major; NaN where not projectable
    double noise_px = 0;                  // observation noise sigma (per axis) from the residuals
    std::vector<cv::Point2d> valid_region;  // closed contour (px) where sigma_px < noise_px
  };
  std::optional<cv::Vec3d> projection_uncertainty_px;  // imager centre, median, max over the observed region
  std::optional<UncertaintyMap> uncertainty_map;
  std::optional<double> imager_coverage;               // fraction of 10x10 cells with a used corner
  std::optional<cv::Vec2d> incidence_range_deg;        // min, max angle off the optical axis
  // --model auto (core/calibrate/model_select.h): what the data chose, over what, when it ran.
  struct ModelSelection {
    std::string criterion;                         // how the candidates were scored
    std::string chosen, runner_up;                 // "method/model"; runner_up empty when alone
    double chosen_score = 0, runner_up_score = 0;  // px
    bool runner_up_score_is_bound = false;         // its scoring stopped once it had lost: a lower bound
    bool board_warp_estimated = false;
    std::string board_warp_rule;                   // "held-out error" | "--board-warp" | "--flat-board"
    std::optional<double> flat_score, bowed_score; // px, when the bow was judged (bowed: may be a bound)
    std::vector<std::string> skipped;              // "method/model: reason" of the candidates that failed
  };
  std::optional<ModelSelection> model_selection;

  // The camera's (core/camera/camera.h).
  std::optional<cv::Point2d> project(const cv::Point3d& X_cam) const { return camera.project(X_cam); }
  std::optional<cv::Point2d> unproject(const cv::Point2d& q) const { return camera.unproject(q); }
  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& q) const { return camera.unproject_ray(q); }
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

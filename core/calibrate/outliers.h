// Outlier rejection for both calibration methods: corners whose reprojection residual is
// far beyond the inlier noise get weight 0, and the calibration is solved again.
//
// Noise scale (robust, 50% breakdown): with e_i = sqrt(w_i) (q_i - project(P_i)) the
// weight-normalised 2-D residuals and z the 2N components of all e_i,
//     sigma = 1.4826 * median_k |z_k - median(z)|            (MAD; 1.4826 = 1/Phi^-1(3/4))
// which estimates the per-axis standard deviation of Gaussian residuals however large the
// outliers are (Rousseeuw & Croux 1993). A corner is an outlier when
//     |e_i| > max(k * sigma, min_threshold_px),   k = 5 by default,
// which for Gaussian inliers (|e|/sigma Rayleigh) wrongly rejects exp(-k^2/2) = 3.7e-6 of
// them. The floor keeps noise-free data (sigma ~ 1e-9) from losing corners to round-off.
// mrcal-calibrate-cameras does the same kind of k-sigma rejection.
#pragma once
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct OutlierOptions {
  double k_sigma = 5.0;            // threshold in units of the robust sigma
  double min_threshold_px = 0.05;  // never call a residual below this an outlier
  int max_rounds = 2;              // reject + re-solve at most this often
  int min_keep_per_view = 6;       // a view keeps at least this many corners (the best ones)
};

struct OutlierThreshold {
  double sigma_px = 0;      // robust per-axis sigma of the normalised residuals
  double threshold_px = 0;  // max(k * sigma, min_threshold_px)
};

// Residuals per view and corner: nullopt where the corner is missing (weight 0) or does not
// project. Indices follow obs.views and the board order; values are q_detected - q_model
// (not weight-normalised).
using Residuals = std::vector<std::vector<std::optional<cv::Point2d>>>;

// q_detected - cal.project_board(pose, board.points[i]) for every present corner. The pose
// of view v is cal.poses[v] when there are as many poses as views, else the one whose
// cal.image_names entry is the view's name (views without one get no residuals).
Residuals reprojection_residuals(const Calibration& cal, const Board& board, const Observations& obs);

// The threshold of the header comment over all present residuals. nullopt when fewer than
// 8 residuals are present (no meaningful statistics).
std::optional<OutlierThreshold> robust_threshold(const Residuals& residuals, const Observations& obs,
                                                 const OutlierOptions& options = {});

// Sets weight 0 for every corner whose normalised residual exceeds `threshold`, except that
// each view keeps at least min_keep_per_view corners (its smallest residuals). Returns the
// number of corners rejected per view.
std::vector<int> mark_outliers(Observations& obs, const Residuals& residuals, double threshold_px,
                               const OutlierOptions& options = {});

// Model-free screening of gross outliers, for when a first solve cannot even start (a method
// whose initialisation breaks on gross outliers). Per view, each present corner is predicted
// by the quadratic  q = a + B (x, y) + C (x^2, xy, y^2)  in board coordinates about it,
// least-squares fitted to its present neighbours in the 5 x 5 window (>= 9 of them; a lens
// is locally smooth, and the quadratic follows the curvature of a fisheye's grid lines that a
// homography misses); e = |q - prediction| / sqrt(1 + [(A^T A)^-1]_00), the prediction
// error over its noise amplification (large where the window is one-sided, at the board's
// edges, A the fit's design matrix); the corner with the largest e is
// flagged and the view re-examined, while
//     e > max(min_px, k * median(e) / 1.1774)
// (1.1774 = median of a unit Rayleigh: median(e) / 1.1774 estimates the per-axis scale of
// the prediction errors). Only a first aid, for the grossest outliers: on a simulated
// 130-degree fisheye (equisolid, 0.3 px noise) k = 14 flags no clean corner and every
// outlier moved by more than 15 px; the model-based rounds afterwards find the rest.
// Returns the corners flagged per view; their weights are set to 0.
struct GridScreenOptions {
  double k = 14.0;      // threshold in units of the robust prediction-error scale
  double min_px = 3.0;  // never flag a prediction error below this
};
std::vector<int> screen_grid_outliers(Observations& obs, const Board& board, const GridScreenOptions& options = {});

// solve(obs) -> judge every corner of obs against that solution -> solve(inliers), up to
// options.max_rounds re-solves, stopping when the inlier set no longer changes (rejections
// are not sticky: a corner condemned by a spoilt first solution can come back). The result
// is the last solve, with per_view_outliers = corners rejected per view in the inlier set it
// was solved on (following obs.views). `solve` must return poses that follow its argument's
// views (or name them in image_names). When the first solve throws NumericalError, the
// corners flagged by screen_grid_outliers are left out of it and it is tried once more (the
// later rounds judge every corner again, so a screened corner that fits comes back).
Calibration solve_with_outlier_rejection(const Board& board, const Observations& obs,
                                         const std::function<Calibration(const Observations&)>& solve,
                                         const OutlierOptions& options = {});

}  // namespace decal

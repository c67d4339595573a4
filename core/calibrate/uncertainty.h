// Projection uncertainty of a calibration, in the spirit of mrcal's projection_uncertainty(
// atinfinity = True): how far the projection of a ray moves, 1-sigma, when the corners are
// detected again with the same noise.
//
// Final least squares: residuals r = sqrt(w) (q_detected - q(theta)) over the used corners,
// theta = (intrinsics a, board bow when refined, per view pose b_i = (omega_i, delta t_i) of the
// update R <- exp([omega]x) R, t <- t + delta t). The free intrinsics are those the method's
// final least squares refines (parameters_refined below; for --no-refine those the joint
// refinement would have refined). With J = dr/dtheta at the solution,
//   sigma^2 = cost / (N - P)                      (N residual components, P parameters)
//   Cov(theta) = sigma^2 (J^T J)^-1,
// computed by the Schur complement on (a, bow): the poses and the bow are marginalised. A
// direction of (a, bow) the corners do not move (eigenvalue below 1e-12 of the largest, the
// Schur complement scaled to unit diagonal) is held: its pseudo-inverse.
//
// A ray v of the camera frame (a point at infinity) projects to q(v; a). Two readings:
//   - fixed ray: dq = J_q da, Var = J_q Cov_aa J_q^T;
//   - with the implied rotation (mrcal's "mean frames"; what is reported): a direction fixed to
//     the boards is seen by the perturbed solution along exp([rho]x) v, rho = mean_i omega_i the
//     common rotation of the poses, so dq = J_q da - J_v [v]x rho; Var uses Cov of (a, rho).
//     A change of the intrinsics that the boards' common rotation absorbs does not count.
// The 1-sigma figure at a pixel is the worst direction, sqrt(largest eigenvalue of Var(q))
// (mrcal's 'worstdirection-stdev'); at each pixel v = unproject(pixel).
//
// Jacobians analytic, from Camera::project (d pixel / d ray, d pixel / d parameters) at the
// solution: valid for every model, and defined up to the model's domain edge (a difference
// quotient there would step outside it).
//
// Map: mrcal's 30 x round(30 H / W) grid of sample_imager. projection_uncertainty_px = (at the
// imager centre, median and max over the grid points inside the convex hull of the used corners).
// valid_intrinsics_region (mrcal's _compute_valid_intrinsics_region, uncertainty criterion): the
// largest outer contour of the grid cells whose 1-sigma is below the observation noise sigma,
// in pixels. A grid point whose pixel has no ray, or whose ray has no projection (past a
// fisheye's image circle), has no 1-sigma: NaN in the map (null in JSON), outside the region
// and out of the median and max.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibrate/options.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

// What the final least squares refined besides the poses.
struct RefinedParameters {
  bool skew = false;
  bool distortion = true;   // all of the model's parameters
  bool centre = false;      // the model's distortion centre
  bool board_warp = false;
};
RefinedParameters parameters_refined(const Calibration& cal, const CalibrateOptions& options);

// 2x2 covariances of the projection of the rays through `pixels` (NaN where not projectable).
struct ProjectionCovariances {
  std::vector<cv::Matx22d> fixed_ray;         // without the implied rotation
  std::vector<cv::Matx22d> implied_rotation;  // with it (mrcal's)
  double noise_px = 0;                        // sigma estimated from the residuals
};
// Throws NumericalError when a used corner does not project or a view's pose is not determined.
ProjectionCovariances projection_covariances(const Calibration& cal, const Board& board, const Observations& obs,
                                             const RefinedParameters& refined, const std::vector<cv::Point2d>& pixels);

// sqrt of the largest eigenvalue.
double worst_direction_sigma(const cv::Matx22d& cov);

// Sets cal.projection_uncertainty_px and cal.uncertainty_map (obs: the calibration's views, the
// used corners in cal.used_weights). On a numerical failure they stay empty and a warning is added.
void fill_projection_uncertainty(Calibration& cal, const Board& board, const Observations& obs,
                                 const CalibrateOptions& options);

}  // namespace decal

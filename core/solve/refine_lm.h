// Levenberg-Marquardt refinement of a plane-based calibration (Zhang 2000 section 3.2;
// paper 2 eq. 9): minimises the weighted reprojection cost
//
//   J = sum_i sum_j w_ij |q_ij - qhat(K, k, R_i, t_i, P_j)|^2
//
// over the intrinsics (alpha = fx, beta = fy, u0 = cx, v0 = cy, gamma = skew), the
// distortion parameters k (and, optionally, the distortion centre) and every view's pose.
// With unit weights this is exactly paper 2's J.
//
// Projection: X = R P + t, q = camera(X) with its Jacobians (core/camera/camera.h: K with the
// model in either domain, Normalized or Pixel, or on rays); the pose's part is analytic here.
//
// Parameter vector: the intrinsic block a = (fx, fy, cx, cy, skew, k_1..k_N[, c_x, c_y])
// minus the fixed entries, and per view a 6-vector (omega, delta_t) of a local update
// R <- exp([omega]x) R, t <- t + delta_t (no singularity of the rotation vector).
// The normal equations have block-arrow structure (each residual touches a and one view):
//   [U   W ] [da]   [-g_a]         U = sum J_a^T J_a (m x m), V_i = J_i^T J_i (6 x 6),
//   [W^T V ] [db] = [-g_b]         W_i = J_a^T J_i
// solved by the Schur complement on the intrinsics, S = U - sum_i W_i V_i^-1 W_i^T, so one
// iteration costs O(views * (6^3 + m^2 * 6) + m^3): linear in the number of views
// (core/solve/block_arrow_lm.h, with fixed-size pose blocks).
// Damping: Marquardt's, (J^T J + lambda diag(J^T J)); a step is accepted when the cost
// does not rise.
#pragma once
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/board_warp.h"
#include "core/camera/camera.h"
#include "core/camera/calibration.h"
#include "core/camera/model.h"
#include "core/observations.h"

namespace decal {

struct LmOptions {
  bool fix_intrinsics = false;     // refine the poses only (K and model stay)
  bool fix_skew = false;           // keep K(0,1)
  bool refine_centre = false;      // also the model's distortion centre (models with a centre)
  std::vector<int> fixed_params;   // indices into model->params() that stay fixed
  int max_iterations = 300;
  double cost_tolerance = 1e-14;   // stop when the relative decrease of J is below this
  double step_tolerance = 1e-14;   // ... or the relative step size is
  // The board's bow (core/board_warp.h): when non-null the board points are bowed by it,
  // and with refine_board_warp its kx, ky are refined too (in place; the last two entries
  // of the intrinsic vector).
  BoardWarp* board_warp = nullptr;
  bool refine_board_warp = false;
};

struct LmResult {
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;  // J
  bool converged = false;                   // a tolerance was met (not the iteration cap)
  // Free entries of the intrinsic vector (fx fy cx cy skew k.. c..) and their covariance
  // sigma^2 S^-1 at the solution (S the Schur complement of J^T J on the intrinsics; its
  // pseudo-inverse, with infinite variances where S is singular: see refine_lm.cc;
  // sigma^2 = J / (residuals - parameters)): the poses' uncertainty is marginalised.
  std::vector<int> free_intrinsics;
  Eigen::MatrixXd intrinsics_covariance;
};

// Projection of board point P through `pose`, with the Jacobians
//   d_q_d_intrinsics  2 x (5 + N + 2)  columns fx fy cx cy skew k_1..k_N cx_d cy_d
//                     (the centre columns are zero for models without a centre)
//   d_q_d_pose        2 x 6            (omega, delta_t) of the local update above
// `model` may be null (pin-hole). std::nullopt when the point is behind the camera or
// outside the model's valid domain.
// `near`, when given, is a pixel expected close to the projection (the detected corner):
// models that invert iteratively start there (same result, fewer iterations). `warp`, when
// given, bows P first (core/board_warp.h); d_q_d_warp (2x2) is then d q / d (kx, ky).
using IntrinsicsJacobian = CameraParamsJacobian;
std::optional<cv::Point2d> project_with_jacobians(const cv::Matx33d& K, const DistortionModel* model,
                                                  const Pose& pose, const cv::Point3d& P,
                                                  IntrinsicsJacobian* d_q_d_intrinsics,
                                                  Eigen::Matrix<double, 2, 6>* d_q_d_pose,
                                                  const cv::Point2d* near = nullptr,
                                                  const BoardWarp* warp = nullptr,
                                                  Eigen::Matrix2d* d_q_d_warp = nullptr);

// The pose after the local update (omega, delta_t).
Pose apply_pose_update(const Pose& pose, const Eigen::Matrix<double, 6, 1>& delta);

// J of eq. 9 for the current parameters (nullopt if some used point is not projectable).
std::optional<double> reprojection_cost(const Board& board, const Observations& obs, const cv::Matx33d& K,
                                        const DistortionModel* model, const std::vector<Pose>& poses,
                                        const BoardWarp& warp = {});

// Refines K, *model and poses in place. Throws NumericalError when the start is not
// projectable (a used corner behind the camera or outside the model's valid domain) or
// the normal equations are singular.
LmResult refine_lm(const Board& board, const Observations& obs, cv::Matx33d& K, DistortionModel* model,
                   std::vector<Pose>& poses, const LmOptions& options = {});

// Standard deviations of fx, fy, cx, cy from res.intrinsics_covariance (NaN for a fixed one,
// infinity for one the views do not determine).
cv::Vec4d intrinsic_sigmas(const LmResult& res);

}  // namespace decal

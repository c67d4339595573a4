// The rig's joint least squares: every camera's intrinsics, every non-reference camera's
// extrinsics cam_from_ref and every frame's ref_from_board, on the reprojection error of
// every corner of every camera:
//
//   F = sum_c sum_{f seen by c} sum_j w_cfj |q_cfj - project_c(E_c B_f P_j)|^2
//
// E_c = cam_from_ref of camera c (identity for the reference), B_f = ref_from_board of frame f,
// project_c camera c's K and native distortion (core/solve/refine_lm.h's projection with its
// Jacobians). Block-arrow structure (core/solve/block_arrow_lm.h): the shared unknowns are
// the cameras' free intrinsics (fx fy cx cy, the model's parameters and its distortion
// centre, as each camera's own method frees them; the skew stays) followed by the 6 (rvec, tvec) of each
// non-reference E_c; one 6-block per frame holds B_f; a frame's residuals are its corners in
// every camera that sees it. Poses take the local update R <- exp([w]x) R, t <- t + d. With
// C = E B (R_C = R_E R_B, t_C = R_E t_B + t_E) and the projection's Jacobian on C's update:
//   dC/d(update of B) = [R_E 0; 0 R_E],   dC/d(update of E) = [I 0; -[R_E t_B]x I].
//
// Outlier rejection across cameras: core/calibrate/outliers.h's rule (5 sigma of the MAD of
// all cameras' normalised residuals together) on the joint solution, then solved again, at
// most OutlierOptions::max_rounds times, until the inlier set no longer changes.
//
// 1-sigma of the extrinsics: sigma^2 S^+ (S the Schur complement of J^T J on the shared
// unknowns, scaled pseudo-inverse; sigma^2 = F / (residuals - unknowns)); reported as the
// worst axis of the rotation (deg) and the norm of the translation's standard deviations.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/board.h"
#include "core/board_warp.h"
#include "core/calibrate/outliers.h"
#include "core/camera/calibration.h"
#include "core/rig/rig_frames.h"
#include "core/solve/block_arrow_lm.h"
#include "core/types.h"

namespace decal {

struct RigSolveOptions {
  int reference = 0;
  std::vector<bool> fix_intrinsics;  // per camera (empty: none fixed)
  std::vector<bool> free_centre;     // per camera: its model's distortion centre is an unknown too
  bool reject_outliers = true;
  OutlierOptions outliers;
  int max_iterations = 200;
};

// The unknowns of the joint solve and their problem, for solve_rig and for tests.
struct RigUnknowns {
  std::vector<cv::Matx33d> K;
  std::vector<std::shared_ptr<DistortionModel>> models;  // owned copies (may be null)
  std::vector<Pose> cam_from_ref;
  std::vector<Pose> ref_from_board;
  // The board's bow (core/board_warp.h), shared by every camera; its kx, ky are the last two
  // shared unknowns when refine_warp.
  BoardWarp warp;
  bool refine_warp = false;
};

class RigProblem {
 public:
  // `views` holds the weights to solve on (0 = left out). free_distortion[c]: the model's
  // parameters of camera c are unknowns (else only fx fy cx cy, or nothing when fixed);
  // free_centre[c] (may be empty): its distortion centre too.
  RigProblem(const Board& board, const RigViews& views, const RigUnknowns& start, int reference,
             const std::vector<bool>& fix_intrinsics, const std::vector<bool>& free_distortion,
             const std::vector<bool>& free_centre = {});
  RigProblem(const RigProblem&) = delete;  // the problem's functions hold `this`
  RigProblem& operator=(const RigProblem&) = delete;
  const BlockArrowProblemT<6>& problem() const { return problem_; }
  Eigen::VectorXd shared() const;                       // x_s of the start
  std::vector<Eigen::Matrix<double, 6, 1>> blocks() const;  // x_b of the start
  RigUnknowns unpack(const Eigen::VectorXd& xs, const std::vector<Eigen::Matrix<double, 6, 1>>& xb) const;
  // Offset of camera c's extrinsics in x_s, or -1 (the reference).
  int extrinsics_offset(int c) const { return ext_offset_[c]; }

 private:
  void apply(const Eigen::VectorXd& xs) const;
  const Board& board_;
  const RigViews& views_;
  RigUnknowns start_;
  int reference_;
  std::vector<std::vector<int>> free_;  // per camera: indices into (fx fy cx cy skew k..)
  std::vector<int> int_offset_, ext_offset_;
  int warp_offset_ = -1;
  int n_shared_ = 0;
  mutable RigUnknowns work_;
  mutable Eigen::VectorXd applied_;
  BlockArrowProblemT<6> problem_;
};

struct RigSolution {
  RigUnknowns unknowns;
  std::vector<Observations> used;          // per camera: its views with the weights solved on
  std::vector<int> outliers;               // per camera: corners rejected
  std::vector<std::optional<cv::Vec2d>> extrinsics_sigma;  // per camera (nullopt: reference)
  std::vector<double> camera_rms;          // per camera, over its used corners
  std::vector<double> frame_rms;           // per frame, over every camera's used corners
  double rms = 0;
  int iterations = 0;
};

// Solves from `start` on rv's corners, starting from the weights of `start_weights` (per
// camera, per view, per corner; empty = rv's). Throws NumericalError when the start is not
// projectable or the normal equations are singular.
RigSolution solve_rig(const Board& board, const RigViews& rv, const RigUnknowns& start,
                      const std::vector<bool>& free_distortion, const RigSolveOptions& options,
                      const std::vector<std::vector<std::vector<double>>>& start_weights = {});

}  // namespace decal

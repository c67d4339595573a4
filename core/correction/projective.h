// The projective point correction of the decoupled method (`--correction projective`,
// the default).
//
// Idea (Ricolfe-Viala 2013 §III, the constraints imposed exactly): an ideal pin-hole image
// of a planar board is a homography image of the board, so it satisfies the cross-ratio,
// straight-line, vanishing-point and horizon constraints identically. We therefore fit,
// jointly over all views v,
//   * a pixel-domain undistortion map U (a distortion family with a free centre c), and
//   * one homography H_v per view (image_from_board),
// minimising the distorted-side (maximum-likelihood for pixel noise) reprojection error
//     J = sum_v sum_i w_vi * || q_d,vi - U^-1(H_v * p_i) ||^2
// U^-1 (the distort direction) is computed by Newton along the ray from c, started at the
// detected corner's radius (2-3 iterations: DivisionModel::distort_with_jacobians_near),
// with its Jacobians from U's by the implicit function theorem. The start uses the cheaper
// whitened form  || M_vi (U(q_d,vi) - H_v p_i) ||^2,  M_vi = (dU/dq_d at q_d,vi)^-1 held
// fixed (equal to first order), but not the end: its minimum is biased by the curvature of
// U at the noisy q_d, by ~sigma^2.
//
// Gauge: U fixes its centre (U(c) = c) and has unit scale there (dU/dq(c) = I): the
// middle of the image is not moved (the paper's CAI idea taken to its limit). This fixes
// the similarity/projective freedom between U and the H_v; for a radially symmetric family
// the centre c is then identifiable and is estimated. The corrected points equal the
// ideal pin-hole points K*[r1 r2 t]*p exactly when the lens is a pixel-domain radial
// distortion about c that the family represents; otherwise up to the family's misfit.
//
// Start: the corners within a radius growing by 1.3 per stage from the central area
// to the farthest corner (each stage from the last solution). Corners the map cannot
// place (outside its valid region, or stretched > 50x, i.e. incidence near 90 deg) are
// left out and counted (excluded_points).
// Solver: Levenberg-Marquardt with the analytic Jacobian (block-arrow normal equations,
// Schur complement on the 8-unknown view blocks: core/solve/block_arrow_lm.h), then a check of the
// same objective by NLopt LD_LBFGS (<= 10 evaluations) with the analytic gradient 2 J^T r
// (roundoff_limited / forced_stop / failure keep the best x). LM rather than NLopt alone:
// LM converges in a few iterations per stage.
// Initialised from homographies of the central points (DLT, cv::findHomography) and
// Fitzgibbon's linear estimate of the coefficients, centre at the image centre. With
// terms = 0 the BIC choice fits 1, 2 and 3 coefficients, each from the previous fit, to
// 1e-6 relative (enough for the BIC's margin), then finishes the chosen one (1e-10, L-BFGS).
//
// J_FL (paper eq. 17-21, §III-G) as a regulariser over views (focal_weight w > 0; off by
// default, and then the problem is exactly the one without it: no extra unknown, no extra
// residual). For each view, two orthogonal pairs of board directions: rows/columns
// (v1 = H e1, v2 = H e2) and the diagonals (v3 = H (e1 + e2), v4 = H (e1 - e2)), homogeneous
// vanishing points. With the principal point at the map's centre c, square pixels and no
// skew, K^-1 v_a . K^-1 v_b = 0 gives
//     f_v^2 = -[(ax - cx az)(bx - cx bz) + (ay - cy az)(by - cy bz)] / (az bz)
// (the two pairs together are Zhang's two constraints h1' w h2 = 0 and h1' w h1 = h2' w h2
// for that K: (h1 + h2)' w (h1 - h2) = h1' w h1 - h2' w h2). Each usable pair adds the row
//     r = sqrt(w) (f_v^2 - phi) / (2 f_ref)
// to its view's block, with phi = f^2 a new shared unknown (stored as phi / f_ref^2, ~1, for
// the solvers' scaling) and f_ref the median f_v over the usable pairs at the start
// (a constant). Form chosen: linear in f^2 (the constraint is linear in 1/f^2 and f^2, not
// in f, so no square root and no sign issue where f_v^2 <= 0 momentarily), and the 1/(2 f_ref)
// scale makes it ~ sqrt(w) (f_v - f) in pixels near the solution: w = 1 weighs a 1 px focal
// disagreement like a 1 px corner residual. Analytic Jacobians w.r.t. the view's 8
// homography unknowns, phi and the centre (focal_pair_residuals below).
// Degenerate pairs (§III-I): a pair is used only when both its vanishing points lie within
// kFocalVpDistance = 20 image half-diagonals of the image centre (the paper correction's
// core/correction/constraints.h threshold) and its f_v^2 is finite and positive, judged once at the start
// of the J_FL rounds (after the growing-region start: every corner in, centre still at its
// start) and held fixed so that the objective stays smooth. A view with no usable pair
// (nearly fronto-parallel board) is excluded from J_FL and named in `warnings`; all views
// excluded with w > 0 -> NumericalError.
// It assumes the principal point at c, so it drags c (the distortion centre) towards the
// principal point wherever the two differ: off by default. Measurements: docs/results.md.
// Only the division family supports it (others: InputError).
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/camera/model.h"
#include "core/camera/registry.h"
#include "core/observations.h"

namespace decal {

struct ProjectiveOptions {
  // Undistortion family used by the correction: "division" (radial, 1/(1 + sum l_k r^2k),
  // `terms` coefficients) is the one with a closed-form U and the fast whitened residual.
  // Any other differentiable Pixel-domain family ("poly-r2", "poly-r2-r4", "poly-r-r2",
  // "rational") runs the division correction first, then re-solves the distorted-side
  // error |q_d - D(H_v p)|^2 exactly with that family from there. Radial families keep
  // their centre free; "rational" keeps the division centre (its centre is a gauge) and its
  // linear/projective part at the identity (identity to first order at c).
  // Measured (equisolid f = 320, sigma = 0.1, 5 seeds; corrected vs ideal points): division
  // 0.14-0.55 px; rational 8-15 px (its quadratic terms trade with the homographies at
  // second order, so the corrected points drift though the fit is 0.35 px); poly-r2-r4
  // 36-70 px (its distort direction cannot reach the periphery). Division is the default.
  std::string family = projective_correction_model();
  // The family's method policy (core/calibrate/method_policy.h), passed by the caller: the
  // parameters held at their identity value (the part of the map the per-view homographies
  // would otherwise absorb) and whether its centre is estimated.
  std::vector<int> family_gauge;
  bool family_fit_centre = true;
  // division coefficients 1..3, or 0 = automatic: each of 1, 2, 3 is fitted and the one
  // with the smallest BIC  J_k + k ln(N) s^2  is kept (s^2 = J_3 / (N - p_3), N residuals).
  // Extra coefficients that only fit noise make the centre and the scale drift at high noise.
  int terms = 0;
  bool free_centre = true;                // estimate c (else fixed at centre_init)
  std::optional<cv::Point2d> centre_init; // default: image centre ((w-1)/2, (h-1)/2)
  double focal_weight = 0.0;              // J_FL regulariser weight w >= 0 (0 = off; see above)
  int max_iterations = 100;               // LM iterations per round
  bool nlopt_polish = true;               // final LD_LBFGS polish
};

struct ProjectiveCorrection {
  Observations corrected;                 // q_o = H_v * p for present points (same layout)
  std::shared_ptr<DistortionModel> model; // fitted U: model->undistort(q_d) = q_o (pixel domain)
  std::vector<cv::Matx33d> homographies;  // image_from_board, one per view (pixels, board units)
  CorrectionStats stats;                  // kind "projective"; cai_* = the central points of the init
  double rms_px = 0;                      // sqrt(J / N) at the end (distorted-side px)
  double seconds = 0;
  int residual_count = 0;                 // N (2 per present corner)
  // Present corners the fitted map cannot place (outside its valid region, or stretched by
  // more than 50x: incidence near 90 deg): weight 0 in `corrected`, not in J.
  int excluded_points = 0;
  // J_FL (focal_weight > 0 only): the fitted common focal length sqrt(phi) (px), the
  // reference f_ref of its residual scale, the number of vanishing-point pairs used, the
  // views excluded as degenerate (indices), and J_FL's part of objective_after (px^2).
  std::optional<double> focal_px;
  double focal_reference_px = 0;
  int focal_pairs = 0;
  std::vector<std::array<bool, 2>> focal_pair_used;  // per view: rows/columns, diagonals
  std::vector<int> focal_degenerate_views;
  double focal_cost = 0;
  std::vector<std::string> warnings;      // one line each (degenerate views for J_FL)
};

// A vanishing point pair is usable for J_FL when both points lie within this many image
// half-diagonals of the image centre (|v_xy - o v_z| <= k * half_diagonal * |v_z|).
constexpr double kFocalVpDistance = 20.0;

// f^2 implied by two orthogonal homogeneous vanishing points a, b (pixels) with the principal
// point c, square pixels and no skew (formula above); optional gradients w.r.t. a, b, c.
// Not finite when a_z b_z = 0.
double focal_squared_from_vanishing_points(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector2d& c, Eigen::Vector3d* d_a = nullptr,
                                           Eigen::Vector3d* d_b = nullptr, Eigen::Vector2d* d_c = nullptr);

// The J_FL rows of one view. h: the 8 unknowns of the normalised homography
// H~ = [h0 h1 h2; h3 h4 h5; h6 h7 1] (image_from_board in q~ = (q - o) / si; board
// coordinates scaled isotropically); centre: c in pixels; phi_scaled = phi / f_ref^2.
// use[k]: pair k (0 rows/columns, 1 diagonals) contributes a row
//     r_k = sqrt_w (si^2 g_k(h, c~) - f_ref^2 phi_scaled) / (2 f_ref),  c~ = (c - o) / si.
// Returns the number of rows written to r (and the Jacobian rows: J_h 8, J_phi 1, J_c 2 per
// row, each optional).
struct FocalScale {
  Eigen::Vector2d image_centre;  // o
  double image_scale = 1;        // si
  double f_ref = 1;
  double sqrt_w = 1;
};
int focal_pair_residuals(const Eigen::Matrix<double, 8, 1>& h, const Eigen::Vector2d& centre, double phi_scaled,
                         const FocalScale& s, const bool use[2], double r[2], Eigen::Matrix<double, 2, 8>* J_h,
                         Eigen::Vector2d* J_phi, Eigen::Matrix2d* J_c);


// Throws NumericalError when too few views/points, the solve diverges, or (focal_weight > 0)
// every view is degenerate for J_FL; InputError on bad options (terms, focal_weight < 0 or not
// finite, focal_weight > 0 with a family other than division).
ProjectiveCorrection correct_projective(const Board& board, const Observations& obs,
                                        cv::Size image_size, const ProjectiveOptions& options);

}  // namespace decal

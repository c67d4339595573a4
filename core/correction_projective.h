// The projective point correction of the decoupled method (`--correction projective`,
// the default; issue 4 item 2).
//
// Idea (Ricolfe-Viala 2013 §III, the constraints imposed exactly): an ideal pin-hole image
// of a planar board is a homography image of the board, so it satisfies the cross-ratio,
// straight-line, vanishing-point and horizon constraints identically. We therefore fit,
// jointly over all views v,
//   * a pixel-domain undistortion map U (a distortion family with a free centre c), and
//   * one homography H_v per view (image_from_board),
// minimising the distorted-side (maximum-likelihood for pixel noise) reprojection error
//     J = sum_v sum_i w_vi * || M_vi * ( U(q_d,vi) - H_v * p_i ) ||^2
// where M_vi = (dU/dq_d at q_d,vi)^-1 is the local inverse Jacobian of U, held fixed within
// one Gauss-Newton round and recomputed between rounds. To first order
// M (U(q_d) - H p) = q_d - U^-1(H p), the distorted-side residual: it weighs every
// corner by its detection noise (the undistorted side alone would over-weight the
// stretched image border by |dU/dq|^2), yet needs only U, which is exact and closed-form
// for the division family (no inner Newton iteration, simple analytic derivatives).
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
// Schur complement on the 8-unknown view blocks: core/decoupled_lm.h), then a final polish
// of the same objective by NLopt LD_LBFGS (<= 50 evaluations) with the analytic gradient
// 2 J^T r (roundoff_limited / forced_stop / failure keep the best x). LM rather than NLopt
// alone: on 15 x 165 corners LM converges in ~20 iterations (tens of ms); the polish
// never changed the result in the 4th digit (measured, stereographic f = 750, 5 seeds).
// Initialised from homographies of the central points (DLT, cv::findHomography) and
// Fitzgibbon's linear estimate of the coefficients, centre at the image centre; the
// BIC's 2- and 3-coefficient fits start from the previous fit.
//
// J_FL (paper eq. 17-21) as a regulariser over views is NOT implemented: focal_weight != 0
// is refused (InputError). With the principal point assumed at c it would also bias the
// fit whenever the distortion centre and the principal point differ (the issue-5 set-ups
// put them 23 px apart), and the homographies already satisfy the projective constraints
// exactly.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibration.h"
#include "core/distortion/model.h"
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
  std::string family = "division";
  // division coefficients 1..3, or 0 = automatic: each of 1, 2, 3 is fitted and the one
  // with the smallest BIC  J_k + k ln(N) s^2  is kept (s^2 = J_3 / (N - p_3), N residuals).
  // Extra coefficients that only fit noise make the centre and the scale drift at high noise.
  int terms = 0;
  bool free_centre = true;                // estimate c (else fixed at centre_init)
  std::optional<cv::Point2d> centre_init; // default: image centre ((w-1)/2, (h-1)/2)
  double focal_weight = 0.0;              // J_FL regulariser weight: only 0 (not implemented)
  int max_iterations = 100;               // LM iterations per round
  bool nlopt_polish = true;               // final LD_LBFGS polish
  bool quiet = true;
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
};

// Throws NumericalError when too few views/points or the solve diverges; InputError on
// bad options.
ProjectiveCorrection correct_projective(const Board& board, const Observations& obs,
                                        cv::Size image_size, const ProjectiveOptions& options);

}  // namespace decal

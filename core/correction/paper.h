// The paper's point correction (`--correction paper`; Ricolfe-Viala et al. 2013, seed 1,
// §III-E..G), taken literally:
//
//  1. focal length: the one given, or the vanishing-point estimate of eq. 19-20
//     (principal point at the image centre, no skew; two focal lengths, or one, fx = fy, when
//     the two-parameter fit gives a non-positive 1/f^2) on the detected corners inside a
//     central disc (0.3 x the image half-diagonal, widened to 0.45, 0.6, 1 until >= 3
//     orthogonal pairs are usable): the least distorted corners, the CAI idea before f is known.
//     Optionally (focal_rounds > 1, off by default) steps 2-3 are run in rounds (the paper
//     recomputes fx, fy inside J_FL, §III-G): a loose correction (ftol focal_round_ftol) with
//     the current estimate, then the estimate from all the corrected points, until it changes
//     by less than focal_rtol or focal_rounds - 1 rounds were run; then the final correction
//     with the last estimate (the CAI re-selected each round, its corners the detected ones,
//     the others starting from the previous round's result);
//  2. central area of the image (CAI, §III-F): a present corner q with incidence angle
//       theta = atan( sqrt( ((u - cu)/fx)^2 + ((v - cv)/fy)^2 ) ) < cai_deg
//     (c = image centre) is held fixed; cai_radius_px = sqrt(fx fy) tan(cai_deg);
//  3. every other present corner is moved to minimise (eq. 28)
//       J = J_CR + J_ST + J_VP + J_HL + J_FL        (core/correction/constraints.h: terms, weights)
//     starting from the detected points, with NLopt LD_LBFGS and the analytic gradient (the
//     paper uses Levenberg-Marquardt; L-BFGS because there are thousands of unknowns and J is a
//     smooth scalar with an analytic gradient). J_CR, J_ST, J_VP, J_HL are sums over views;
//     J_FL couples the views only through phi = (s^2/fx^2, s^2/fy^2), its least-squares fit
//     (eq. 20) over all views: J(x) = min_phi sum_v J_v(x_v; phi). So J is minimised
//     block-coordinate, linear in the number of views: with phi held, each view's J_v(x_v; phi)
//     is minimised alone (ProjectiveConstraints::evaluate_view, O(corners of one view) per
//     evaluation); then phi is updated, in rounds until a round lowers J by less than
//     coupling_ftol (relative) or coupling_rounds were run. This is the paper's loop (§III-G:
//     lines, vanishing points, horizons and focal lengths computed from the points, then the
//     points corrected, repeated). Round 1 holds phi at the focal length of step 1 (the fit to
//     the detected points is far off: their outer lines are bent); then phi <- its fit to the
//     corrected points, accelerated by a secant (Anderson(1)) step on the residual fit - phi,
//     because the plain update crawls (the views follow phi, so the fit moves a little each
//     round). A secant step that raises J is undone (the plain fit from the last points
//     instead), so after round 1 J never rises, and a fixed point (phi = its fit, every view
//     stationary) is a stationary point of the paper's J (envelope theorem on phi): with tight
//     tolerances the result is the joint minimum. Measurements: docs/results.md.
//
// Stopping criteria (options), per view solve: relative change of J_v below ftol_rel, or every
// coordinate changing by less than xtol_px, or max_evaluations evaluations of J_v; over the
// whole correction: coupling_ftol / coupling_rounds, and max_seconds. NLopt's roundoff_limited /
// forced_stop keep the last x, not the best; the best point evaluated is kept in every
// solve; NLopt's generic failure (L-BFGS's line search giving up where J_FL jumps, as on a
// floating view) keeps the best point too. "iterations" counts evaluations of one view's J_v
// and its gradient, summed over views, rounds and focal rounds (one evaluation of the whole J
// costs one per view).
//
// Limitations of the method:
//  - the CAI corners themselves carry the lens's distortion (the CAI only bounds it), and the
//    correction inherits it: where nearly every corner is in the CAI nothing moves;
//  - J is invariant under a homography of one view's points, so a view with no (or < 4) CAI
//    corners is fixed only through J_FL and its correction floats.
//
// Degenerate views (§III-I): views whose vanishing points are all (nearly) at infinity are
// excluded from J_FL with a warning; when every view is degenerate -> NumericalError. Lens
// distortion bends the lines of a fronto-parallel board so that their fits meet at finite
// points, so this is judged on the detected corners and again on the corrected ones; a focal
// estimate that fails (1/f^2 <= 0), the usual symptom on distorted fronto-parallel views, is
// a NumericalError too.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/correction/constraints.h"
#include "core/observations.h"

namespace decal {

struct PaperCorrectionOptions {
  double cai_deg = 25.0;             // CAI incidence angle (paper eq. 27)
  std::optional<double> focal_px;    // known focal length (fx = fy); else estimated
  double ftol_rel = 1e-4;            // stop a view's solve: relative change of J_v
  double xtol_px = 1e-6;             // stop a view's solve: change of every coordinate, px
  int max_evaluations = 20000;       // stop a view's solve: evaluations of J_v
  double coupling_ftol = 1e-3;       // stop the rounds: relative decrease of J in a round
  int coupling_rounds = 10;          // stop the rounds: at most this many
  double coupling_max_step = 10;     // the secant step on phi: at most this x the plain one
  double max_seconds = 0;            // stop: wall time of the minimisation (0 = no limit)
  int focal_rounds = 1;              // estimated focal: at most this many corrections
  double focal_rtol = 0.01;          // ... stopping when fx, fy change less than this
  double focal_round_ftol = 1e-3;    // ftol_rel of the rounds before the final correction
  int lbfgs_memory = 10;             // L-BFGS stored corrections (NLopt's default, 1.3e6 / n,
                                     // makes each step O(n^2) for thousands of unknowns)
  ConstraintOptions constraints;     // normalization_px is set to sqrt(fx fy)
};

struct PaperCorrection {
  Observations corrected;            // same structure as the input; CAI corners unchanged
  CorrectionStats stats;             // kind "paper"
  TermValues before, after;          // per term (px^2, core/correction/constraints.h weights)
  cv::Vec2d focal_px{0, 0};          // (fx, fy) used for the CAI and the normalisation
  bool focal_estimated = false;      // from the vanishing points (else given)
  std::vector<cv::Vec2d> focal_history;  // per round (the first from the detected points, the
                                         // last the one used)
  std::optional<cv::Vec2d> focal_after;  // vanishing-point estimate on the corrected points
  std::vector<int> degenerate_views; // excluded from J_FL
  std::vector<std::string> warnings; // one line each, for "decal: warning: ..."
  std::string stop_reason;           // why the rounds stopped, NLopt's results of the last round
  int coupling_rounds = 0;           // rounds of per-view solves (of the final correction)
  double seconds = 0;
};

// Throws NumericalError when all views are degenerate, or the focal length cannot be
// estimated (and none was given); InputError on bad options.
PaperCorrection correct_paper(const Board& board, const Observations& obs, cv::Size image_size,
                              const PaperCorrectionOptions& options = {});

}  // namespace decal

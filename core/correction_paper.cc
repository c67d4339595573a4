#include "core/correction_paper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <nlopt.hpp>

#include "core/error.h"

namespace decal {

namespace {

std::string nlopt_result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval reached";
    case nlopt::MAXTIME_REACHED: return "maxtime reached";
    default: return "nlopt result " + std::to_string(static_cast<int>(r));
  }
}

// The free unknowns: the moved corners' coordinates inside the full point vector.
struct Problem {
  const ProjectiveConstraints* constraints;
  std::vector<double> x;        // full vector (CAI and missing entries fixed)
  std::vector<int> free_index;  // positions in x of the unknowns
  std::vector<double> grad_full;
  std::vector<double> best_z;
  double best_j = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

double objective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  auto* p = static_cast<Problem*>(data);
  for (size_t k = 0; k < z.size(); ++k) p->x[p->free_index[k]] = z[k];
  const double j = p->constraints->evaluate(p->x, grad.empty() ? nullptr : &p->grad_full).total();
  if (!grad.empty())
    for (size_t k = 0; k < z.size(); ++k) grad[k] = p->grad_full[p->free_index[k]];
  ++p->evaluations;
  if (std::isfinite(j) && j < p->best_j) {
    p->best_j = j;
    p->best_z = z;
  }
  return j;
}

// Steps 2-4 for a given focal length. J before is evaluated at the detected points.
PaperCorrection correct_with_focal(const Board& board, const Observations& obs, cv::Size image_size,
                                   const PaperCorrectionOptions& options, cv::Vec2d focal,
                                   const Observations* start) {
  PaperCorrection out;
  out.focal_px = focal;
  const double f_mean = std::sqrt(focal[0] * focal[1]);

  // 2. The objective, normalised by the focal length (phi ~ 1 in J_FL).
  ConstraintOptions copt = options.constraints;
  copt.normalization_px = f_mean;
  const ProjectiveConstraints constraints(board, obs, image_size, copt);
  for (size_t v = 0; v < obs.views.size(); ++v)
    if (constraints.degenerate_views()[v]) {
      out.degenerate_views.push_back(static_cast<int>(v));
      out.warnings.push_back("view " + obs.views[v].name +
                             ": no orthogonal pair of finite vanishing points (nearly fronto-parallel board or "
                             "too few lines): excluded from the focal-length constraint J_FL");
    }

  // 3. CAI: held fixed.
  const cv::Point2d c = constraints.centre();
  const double tan_cai = std::tan(options.cai_deg * CV_PI / 180.0);
  Problem problem;
  problem.constraints = &constraints;
  problem.x = constraints.pack(obs);
  const int n = board.size();
  for (size_t v = 0; v < obs.views.size(); ++v) {
    int held = 0;
    for (int i = 0; i < n; ++i) {
      if (!obs.views[v].present(i)) continue;
      const cv::Point2d y = obs.views[v].points[i] - c;
      const double rho = std::hypot(y.x / focal[0], y.y / focal[1]);  // tan(theta)
      if (rho < tan_cai) {
        ++held;
      } else {
        problem.free_index.push_back(2 * (static_cast<int>(v) * n + i));
        problem.free_index.push_back(2 * (static_cast<int>(v) * n + i) + 1);
      }
    }
    out.stats.cai_points += held;
    if (held < 4)
      out.warnings.push_back("view " + obs.views[v].name + ": only " + std::to_string(held) +
                             " corners in the CAI: its correction is anchored only through J_FL");
  }
  out.stats.kind = "paper";
  out.stats.cai_radius_px = f_mean * tan_cai;
  out.stats.moved_points = static_cast<int>(problem.free_index.size() / 2);
  out.before = constraints.evaluate(problem.x);
  out.stats.objective_before = out.before.total();

  // 4. Minimise J over the moved corners.
  // The moved corners start from `start` (a previous round's result) when given.
  const std::vector<double> x_start = start ? constraints.pack(*start) : problem.x;
  std::vector<double> z(problem.free_index.size());
  for (size_t k = 0; k < z.size(); ++k) z[k] = x_start[problem.free_index[k]];
  if (!z.empty()) {
    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(z.size()));
    opt.set_min_objective(objective, &problem);
    opt.set_ftol_rel(options.ftol_rel);
    opt.set_xtol_abs(options.xtol_px);
    opt.set_maxeval(options.max_evaluations);
    opt.set_vector_storage(static_cast<unsigned>(std::max(1, options.lbfgs_memory)));
    if (options.max_seconds > 0) opt.set_maxtime(options.max_seconds);
    double j = 0;
    try {
      out.stop_reason = nlopt_result_name(opt.optimize(z, j));
    } catch (const nlopt::roundoff_limited&) {
      out.stop_reason = "roundoff limited";
    } catch (const nlopt::forced_stop&) {
      out.stop_reason = "forced stop";
    } catch (const std::invalid_argument& e) {
      throw NumericalError(std::string("NLopt rejected the paper correction problem: ") + e.what());
    }
    if (!problem.best_z.empty()) z = problem.best_z;
    for (size_t k = 0; k < z.size(); ++k) problem.x[problem.free_index[k]] = z[k];
  } else {
    out.stop_reason = "no corner outside the CAI";
  }
  out.stats.iterations = problem.evaluations;
  out.after = constraints.evaluate(problem.x);
  out.stats.objective_after = out.after.total();
  if (!std::isfinite(out.stats.objective_after))
    throw NumericalError("the paper correction diverged (J is not finite)");
  out.corrected = obs;
  constraints.unpack(problem.x, &out.corrected);
  out.focal_after = constraints.focal_from_vanishing_points(problem.x);
  return out;
}

// The vanishing-point focal length (eq. 19-20) from the corners inside a central disc of
// radius kCentralFractions[k] x the image half-diagonal (the least distorted ones: on 640x480
// stereographic f = 250 px data all corners give 390/530 px, the inner 0.3 give 245-260 px),
// widening the disc until at least kMinFocalPairs orthogonal pairs are usable and 1/f^2 > 0;
// two focal lengths, else one (fx = fy).
constexpr double kCentralFractions[] = {0.3, 0.45, 0.6, 1.0};
constexpr int kMinFocalPairs = 3;

std::optional<cv::Vec2d> estimate_focal(const Board& board, const Observations& obs, cv::Size image_size,
                                        const ConstraintOptions& copt) {
  const cv::Point2d c((image_size.width - 1) / 2.0, (image_size.height - 1) / 2.0);
  const double half_diagonal = 0.5 * std::hypot(image_size.width, image_size.height);
  for (double fraction : kCentralFractions) {
    Observations central = obs;
    for (View& v : central.views)
      for (int i = 0; i < board.size(); ++i)
        if (cv::norm(v.points[i] - c) > fraction * half_diagonal) v.weights[i] = 0;
    const ProjectiveConstraints pc(board, central, image_size, copt);
    if (pc.focal_pairs() < kMinFocalPairs && fraction < 1.0) continue;
    const std::vector<double> x = pc.pack(central);
    auto f = pc.focal_from_vanishing_points(x);
    if (!f) f = pc.focal_from_vanishing_points(x, true);
    if (f) return f;
  }
  return std::nullopt;
}

}  // namespace

PaperCorrection correct_paper(const Board& board, const Observations& obs, cv::Size image_size,
                              const PaperCorrectionOptions& options) {
  if (!(options.cai_deg > 0 && options.cai_deg < 90))
    throw InputError("--cai-deg: must be in (0, 90) degrees, got " + std::to_string(options.cai_deg));
  if (options.focal_px && !(*options.focal_px > 0))
    throw InputError("--focal: must be positive");
  if (options.focal_rounds < 1) throw InputError("paper correction: focal_rounds must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();

  // 1. Degenerate views and the focal length (eq. 19-20 on the detected points, or given).
  ConstraintOptions copt = options.constraints;
  copt.normalization_px = 0;  // image half-diagonal for the estimate
  const ProjectiveConstraints initial(board, obs, image_size, copt);
  int non_degenerate = 0;
  for (bool d : initial.degenerate_views()) non_degenerate += !d;
  if (non_degenerate == 0)
    throw NumericalError("all " + std::to_string(obs.views.size()) +
                         " views are degenerate for the paper correction: nearly fronto-parallel boards "
                         "(vanishing points at infinity) or too few lines (Ricolfe-Viala 2013 §III-I)");
  cv::Vec2d focal;
  if (options.focal_px) {
    focal = cv::Vec2d(*options.focal_px, *options.focal_px);
  } else {
    const auto f = estimate_focal(board, obs, image_size, copt);
    if (!f)
      throw NumericalError("the focal length cannot be estimated from the vanishing points of the detected "
                           "corners (1/f^2 <= 0): the views may be degenerate (nearly fronto-parallel boards, "
                           "Ricolfe-Viala 2013 §III-I); give --focal or tilted views");
    focal = *f;
  }

  // Rounds (estimated focal only): correct loosely (ftol focal_round_ftol) with the current
  // focal length and re-estimate it from the corrected points, until it changes by less than
  // focal_rtol; then the final correction to ftol_rel with the last estimate, warm-started
  // from the last round's corrected points.
  std::vector<cv::Vec2d> history{focal};
  int evaluations = 0;
  std::optional<Observations> start;
  if (!options.focal_px) {
    PaperCorrectionOptions loose = options;
    loose.ftol_rel = std::max(options.ftol_rel, options.focal_round_ftol);
    for (int round = 1; round < options.focal_rounds; ++round) {
      const PaperCorrection r = correct_with_focal(board, obs, image_size, loose, focal, start ? &*start : nullptr);
      evaluations += r.stats.iterations;
      start = r.corrected;
      if (!r.focal_after) break;
      const cv::Vec2d next = *r.focal_after;
      const double change =
          std::max(std::abs(next[0] - focal[0]) / focal[0], std::abs(next[1] - focal[1]) / focal[1]);
      focal = next;
      history.push_back(focal);
      if (change < options.focal_rtol) break;
    }
  }
  PaperCorrection out = correct_with_focal(board, obs, image_size, options, focal, start ? &*start : nullptr);
  evaluations += out.stats.iterations;
  // Distortion bends the lines of a fronto-parallel board so that their fits meet at finite
  // points: judge degeneracy again on the corrected corners.
  const ProjectiveConstraints corrected(board, out.corrected, image_size, copt);
  int still = 0;
  for (bool d : corrected.degenerate_views()) still += !d;
  if (still == 0)
    throw NumericalError("all " + std::to_string(obs.views.size()) +
                         " views are degenerate for the paper correction: after correction their vanishing "
                         "points are at infinity (nearly fronto-parallel boards, Ricolfe-Viala 2013 §III-I)");
  out.focal_estimated = !options.focal_px;
  out.focal_history = history;
  out.stats.iterations = evaluations;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace decal

#include "core/correction/paper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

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

// One view's problem with phi held fixed in J_FL: the view's moved corners' coordinates
// inside its 2N-vector.
struct ViewProblem {
  const ProjectiveConstraints* constraints = nullptr;
  int view = 0;
  std::optional<cv::Vec2d> phi;
  std::vector<double> xv;       // the view's 2N coordinates (CAI and missing entries fixed)
  std::vector<int> free_index;  // positions in xv of the unknowns
  std::vector<double> grad_full;
  std::vector<double> best_z;
  double best_j = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

double objective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  auto* p = static_cast<ViewProblem*>(data);
  for (size_t k = 0; k < z.size(); ++k) p->xv[p->free_index[k]] = z[k];
  const double j =
      p->constraints->evaluate_view(p->view, p->xv, p->phi, grad.empty() ? nullptr : &p->grad_full).total();
  if (!grad.empty())
    for (size_t k = 0; k < z.size(); ++k) grad[k] = p->grad_full[p->free_index[k]];
  ++p->evaluations;
  if (std::isfinite(j) && j < p->best_j) {
    p->best_j = j;
    p->best_z = z;
  }
  return j;
}

// Minimises J_v(. ; p.phi) over p's unknowns from p.xv with LD_LBFGS; p.xv ends at the best
// point evaluated. Returns NLopt's result (text).
std::string solve_view(ViewProblem& p, const PaperCorrectionOptions& options, double seconds_left) {
  std::vector<double> z(p.free_index.size());
  for (size_t k = 0; k < z.size(); ++k) z[k] = p.xv[p.free_index[k]];
  nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(z.size()));
  opt.set_min_objective(objective, &p);
  opt.set_ftol_rel(options.ftol_rel);
  opt.set_xtol_abs(options.xtol_px);
  opt.set_maxeval(options.max_evaluations);
  opt.set_vector_storage(static_cast<unsigned>(std::max(1, options.lbfgs_memory)));
  if (seconds_left > 0) opt.set_maxtime(seconds_left);
  std::string reason;
  double j = 0;
  try {
    reason = nlopt_result_name(opt.optimize(z, j));
  } catch (const nlopt::roundoff_limited&) {
    reason = "roundoff limited";
  } catch (const nlopt::forced_stop&) {
    reason = "forced stop";
  } catch (const std::invalid_argument& e) {
    throw NumericalError(std::string("NLopt rejected the paper correction problem: ") + e.what());
  } catch (const std::runtime_error& e) {
    // NLOPT_FAILURE (a plain std::runtime_error; the objective throws nothing): L-BFGS's line
    // search gave up. Measured where: a floating view (few CAI corners) on which J_FL jumps
    // between 7 and 1.6e5 px^2 from one trial point to the next while the other terms change
    // smoothly: a family's vanishing point (the smallest eigenvector of M_F) is ill-defined
    // there (equidistant f = 200, seed 1, view 3 of 15, second round). The best point
    // evaluated is kept, as for roundoff_limited.
    if (p.best_z.empty()) throw NumericalError(std::string("NLopt failed on the paper correction: ") + e.what());
    reason = "failure (line search; best point kept)";
  }
  if (!p.best_z.empty()) z = p.best_z;
  for (size_t k = 0; k < z.size(); ++k) p.xv[p.free_index[k]] = z[k];
  return reason;
}

// The paper correction's figures after one focal length: the coupling rounds' counts and
// the last round's NLopt results, for PaperCorrection::stop_reason.
struct Coupling {
  int evaluations = 0, rounds = 0, reverted = 0;
  bool converged = false, out_of_time = false;
  std::map<std::string, int> reasons;  // of the last round's per-view solves
};

// 2. The objective, normalised by the focal length (phi ~ 1 in J_FL); the views without
// J_FL's pair named in `out`'s warnings.
ProjectiveConstraints focal_constraints(const Board& board, const Observations& obs, cv::Size image_size,
                                        const PaperCorrectionOptions& options, double f_mean, PaperCorrection& out) {
  ConstraintOptions copt = options.constraints;
  copt.normalization_px = f_mean;
  ProjectiveConstraints constraints(board, obs, image_size, copt);
  for (size_t v = 0; v < obs.views.size(); ++v)
    if (constraints.degenerate_views()[v]) {
      out.degenerate_views.push_back(static_cast<int>(v));
      out.warnings.push_back("view " + obs.views[v].name +
                             ": no orthogonal pair of finite vanishing points (nearly fronto-parallel board or "
                             "too few lines): excluded from the focal-length constraint J_FL");
    }
  return constraints;
}

// 3. CAI: held fixed. One problem per view (its moved corners); the CAI's figures in `out`.
std::vector<ViewProblem> cai_problems(const ProjectiveConstraints& constraints, const Observations& obs, int n,
                                      cv::Vec2d focal, double f_mean, double cai_deg, PaperCorrection& out) {
  const cv::Point2d c = constraints.centre();
  const double tan_cai = std::tan(cai_deg * CV_PI / 180.0);
  std::vector<ViewProblem> problems(obs.views.size());
  int moved = 0;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    ViewProblem& p = problems[v];
    p.constraints = &constraints;
    p.view = static_cast<int>(v);
    int held = 0;
    for (int i = 0; i < n; ++i) {
      if (!obs.views[v].present(i)) continue;
      const cv::Point2d y = obs.views[v].points[i] - c;
      const double rho = std::hypot(y.x / focal[0], y.y / focal[1]);  // tan(theta)
      if (rho < tan_cai) {
        ++held;
      } else {
        p.free_index.push_back(2 * i);
        p.free_index.push_back(2 * i + 1);
      }
    }
    moved += static_cast<int>(p.free_index.size() / 2);
    out.stats.cai_points += held;
    if (held < 4)
      out.warnings.push_back("view " + obs.views[v].name + ": only " + std::to_string(held) +
                             " corners in the CAI: its correction is anchored only through J_FL");
  }
  out.stats.kind = "paper";
  out.stats.cai_radius_px = f_mean * tan_cai;
  out.stats.moved_points = moved;
  return problems;
}

// The end of the time allowed (options.max_seconds after the start).
using Deadline = decltype(std::chrono::steady_clock::now() + std::chrono::duration<double>(1));

// One round of 4.: each view's problem solved alone with `phi` held, x updated in place;
// the time left is checked before each view.
void solve_views(std::vector<ViewProblem>& problems, std::vector<double>& x, const std::optional<cv::Vec2d>& phi,
                 int n, const PaperCorrectionOptions& options, Deadline deadline,
                 Coupling& c) {
  for (size_t v = 0; v < problems.size() && !c.out_of_time; ++v) {
    ViewProblem& p = problems[v];
    if (p.free_index.empty()) continue;
    p.phi = phi;
    p.xv.assign(x.begin() + 2 * v * n, x.begin() + 2 * (v + 1) * n);
    p.best_z.clear();
    p.best_j = std::numeric_limits<double>::infinity();
    p.evaluations = 0;
    double left = 0;
    if (options.max_seconds > 0) {
      left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (!(left > 0)) {
        c.out_of_time = true;
        c.reasons["maxtime reached"]++;
        break;
      }
    }
    const std::string reason = solve_view(p, options, left);
    c.reasons[reason]++;
    c.out_of_time = reason == "maxtime reached";
    c.evaluations += p.evaluations;
    std::copy(p.xv.begin(), p.xv.end(), x.begin() + 2 * v * n);
  }
}

// The plain block-coordinate step phi <- fit(x) crawls (the views follow phi, so the
// fit moves only a little each round): Anderson(1) / secant on the residual
// r(phi) = fit - phi, whose zero is the fixed point. Kept only if J falls (the caller
// forgets the last step when it does not).
struct PhiSecant {
  cv::Vec2d last_phi, last_residual;  // the previous round's
  bool have_last = false;

  // The next phi after `phi`, whose views' points fit `fit`; `extrapolated` when a secant step.
  cv::Vec2d next(const cv::Vec2d& phi, const cv::Vec2d& fit, double max_step, bool& extrapolated) {
    const cv::Vec2d r = fit - phi;
    cv::Vec2d next = fit;
    extrapolated = false;
    if (have_last) {
      const cv::Vec2d dr = r - last_residual, dphi = phi - last_phi;
      const double drr = dr.dot(dr);
      if (drr > 0) {
        const double gamma = dr.dot(r) / drr;
        cv::Vec2d step = r - gamma * (dphi + dr);
        const double limit = max_step * cv::norm(r);
        if (cv::norm(step) > limit) step *= limit / cv::norm(step);
        const cv::Vec2d trial = phi + step;
        if (trial[0] > 0 && trial[1] > 0) {
          next = trial;
          extrapolated = true;
        }
      }
    }
    last_phi = phi;
    last_residual = r;
    have_last = true;
    return next;
  }
};

// 4. Minimise J over the moved corners, block-coordinate (header, step 3): with phi held
// the views are independent problems, each minimised alone; then phi is updated. With phi =
// its fit, every round lowers J(x, phi) = sum_v J_v(x_v; phi), whose minimum over phi is the
// paper's J(x); a secant step on phi that raises J is undone.
Coupling couple_views(const ProjectiveConstraints& constraints, std::vector<ViewProblem>& problems,
                      std::vector<double>& x, int n, cv::Vec2d focal, double f_mean, int moved,
                      const PaperCorrectionOptions& options) {
  const Deadline deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.max_seconds);
  Coupling c;
  c.converged = moved == 0;
  // The first round's phi from the focal length that chose the CAI (the detected points' own
  // fit is far off: their outer lines are bent, 390/530 px for 250).
  std::optional<cv::Vec2d> phi;
  if (constraints.focal_pairs() > 0)
    phi = constraints.equal_focal() ? cv::Vec2d(1, 1)
                                    : cv::Vec2d(f_mean * f_mean / (focal[0] * focal[0]),
                                                f_mean * f_mean / (focal[1] * focal[1]));
  PhiSecant secant;
  bool extrapolated = false;
  std::vector<double> x_last = x;
  double j_last = constraints.evaluate(x).total();
  while (!c.converged && !c.out_of_time && c.rounds < options.coupling_rounds) {
    ++c.rounds;
    c.reasons.clear();
    solve_views(problems, x, phi, n, options, deadline, c);
    const double j = constraints.evaluate(x).total();
    if (extrapolated && !(j <= j_last)) {
      // the secant step overshot: back to the last round's points and the plain fit
      x = x_last;
      phi = constraints.fitted_phi(x);
      secant.have_last = false;
      extrapolated = false;
      ++c.reverted;
      continue;
    }
    c.converged = !(j_last - j > options.coupling_ftol * std::abs(j));
    const std::optional<cv::Vec2d> fit = constraints.fitted_phi(x);
    if (!phi || !fit) {  // no J_FL: the views are independent, one round solves them
      c.converged = true;
    } else {
      phi = secant.next(*phi, *fit, options.coupling_max_step, extrapolated);
    }
    x_last = x;
    j_last = j;
  }
  return c;
}

// What stopped the coupling rounds, and the last round's per-view results.
std::string stop_reason(int moved, const Coupling& c) {
  if (moved == 0) return "no corner outside the CAI";
  std::string reason = std::to_string(c.rounds) + " round" + (c.rounds == 1 ? "" : "s") + " of per-view solves (" +
                       (c.converged ? "J changed by < coupling_ftol"
                        : c.out_of_time ? "maxtime reached"
                                        : "coupling_rounds reached") +
                       ")" + (c.reverted ? ", " + std::to_string(c.reverted) + " reverted" : std::string()) +
                       "; last round:";
  for (const auto& [r, count] : c.reasons) reason += " " + std::to_string(count) + " " + r + ",";
  reason.pop_back();
  return reason;
}

// Steps 2-4 for a given focal length. J before is evaluated at the detected points.
PaperCorrection correct_with_focal(const Board& board, const Observations& obs, cv::Size image_size,
                                   const PaperCorrectionOptions& options, cv::Vec2d focal,
                                   const Observations* start) {
  PaperCorrection out;
  out.focal_px = focal;
  const double f_mean = std::sqrt(focal[0] * focal[1]);
  const ProjectiveConstraints constraints = focal_constraints(board, obs, image_size, options, f_mean, out);
  const int n = board.size();
  std::vector<ViewProblem> problems = cai_problems(constraints, obs, n, focal, f_mean, options.cai_deg, out);
  const int moved = out.stats.moved_points;
  std::vector<double> x = constraints.pack(obs);
  out.before = constraints.evaluate(x);
  out.stats.objective_before = out.before.total();

  // The moved corners start from `start` (a previous round's result) when given.
  if (start) {
    const std::vector<double> xs = constraints.pack(*start);
    for (size_t v = 0; v < problems.size(); ++v)
      for (int k : problems[v].free_index) x[2 * v * n + k] = xs[2 * v * n + k];
  }
  const Coupling c = couple_views(constraints, problems, x, n, focal, f_mean, moved, options);
  out.stop_reason = stop_reason(moved, c);
  out.coupling_rounds = c.rounds;
  out.stats.iterations = c.evaluations;
  out.after = constraints.evaluate(x);
  out.stats.objective_after = out.after.total();
  if (!std::isfinite(out.stats.objective_after))
    throw NumericalError("the paper correction diverged (J is not finite)");
  out.corrected = obs;
  constraints.unpack(x, &out.corrected);
  out.focal_after = constraints.focal_from_vanishing_points(x);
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
  const cv::Point2d c = image_centre(image_size);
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

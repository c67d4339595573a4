#include "core/calibrate/model_select.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/heldout.h"
#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/refine_lm.h"

namespace decal {

namespace {

// A request's held-out SSE over `corners` test corners and its score (px); `bound`: its scoring
// stopped once it had lost, the score a lower bound.
struct HeldOutScore {
  double score = 0;
  double sse = 0;
  long corners = 0;
  bool bound = false;
};

struct Fold {
  Observations train, test;
  long test_corners = 0;
};

// The views `views` of obs; a view of more than kThinAbove corners keeps those of even row and
// column, a quarter that still spans the board (the screening's cost is ~linear in corners,
// its choices hardly depend on their density).
Observations subset(const Observations& obs, const std::vector<int>& views) {
  Observations o;
  o.width = obs.width;
  o.height = obs.height;
  for (int v : views) {
    View view = obs.views[v];
    if (view.count_present() > kThinAbove)
      for (int i = 0; i < static_cast<int>(view.weights.size()); ++i)
        if ((i / obs.width) % 2 || (i % obs.width) % 2) view.weights[i] = 0.0;
    o.views.push_back(std::move(view));
  }
  return o;
}

// The folds of the header comment; empty below 4 views.
std::vector<Fold> make_folds(const Observations& obs) {
  const int n = static_cast<int>(obs.views.size());
  std::vector<int> screened;
  const int m = std::min(n, kMaxScreenedViews);
  for (int i = 0; i < m; ++i) screened.push_back(static_cast<int>(static_cast<long>(i) * n / m));
  std::vector<std::vector<int>> test_sets;
  if (m >= 8) {
    test_sets.resize(2);
    for (int i = 0; i < m; ++i) test_sets[i % 2].push_back(screened[i]);
  } else if (m >= 4) {
    for (int v : screened) test_sets.push_back({v});
  }
  std::vector<Fold> folds;
  for (const auto& test : test_sets) {
    std::vector<int> train;
    for (int v : screened)
      if (std::find(test.begin(), test.end(), v) == test.end()) train.push_back(v);
    Fold f;
    f.train = subset(obs, train);
    f.test = subset(obs, test);
    for (const auto& view : f.test.views) f.test_corners += view.count_present();
    folds.push_back(std::move(f));
  }
  return folds;
}

std::string name_of(const CalibrateOptions& r) { return r.method + "/" + r.model; }

std::string reason_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown failure";
  }
}

// Squared reprojection errors of the test views with the calibration's intrinsics fixed, each
// pose by PnP on the corners' rays (core/calibrate/heldout.h), then a loose LM on the pixels.
double held_out_sse(const Calibration& cal, const Board& board, const Observations& test) {
  double sse = 0;
  for (const auto& view : test.views) {
    LmOptions loose;
    loose.max_iterations = 30;
    loose.cost_tolerance = 1e-10;
    const Pose pose = fit_view_pose(cal, board, test, view, loose);
    for (int j = 0; j < board.size(); ++j) {
      if (!view.present(j)) continue;
      const auto q = cal.project_board(pose, board.points[j]);
      if (!q) throw NumericalError("test view " + view.name + ": a corner does not project");
      const cv::Point2d e = *q - view.points[j];
      sse += e.dot(e);
    }
  }
  return sse;
}

// The held-out score of a request on the folds; nullopt with *failure set when a fold fails.
// Stops once the SSE passes give_up_sse (infinity: never).
std::optional<HeldOutScore> score_on(const Board& board, const std::vector<Fold>& folds, const CalibrateOptions& request,
                                     const RequestSolve& solve, double give_up_sse, std::exception_ptr* failure) {
  HeldOutScore s;
  for (size_t f = 0; f < folds.size(); ++f) {
    try {
      const Calibration cal = solve(folds[f].train, request);
      const double sse = held_out_sse(cal, board, folds[f].test);
      if (!std::isfinite(sse)) throw NumericalError("held-out error is not finite");
      s.sse += sse;
      s.corners += folds[f].test_corners;
    } catch (const InputError&) {
      throw;  // the request itself is wrong: not a property of the candidate
    } catch (const std::exception&) {
      if (failure) *failure = std::current_exception();
      return std::nullopt;
    }
    if (s.sse > give_up_sse && f + 1 < folds.size()) {
      s.bound = true;
      for (size_t g = f + 1; g < folds.size(); ++g) s.corners += folds[g].test_corners;
      break;
    }
  }
  s.score = std::sqrt(s.sse / std::max(1L, s.corners));
  return s;
}

// The SSE a later request must beat to win against `best` (kWinMargin on the score).
double winning_sse(const HeldOutScore& best) { return best.sse * (1 - kWinMargin) * (1 - kWinMargin); }

// record.chosen / runner_up from ranked.
void name_choice(ModelChoice& choice) {
  Calibration::ModelSelection& rec = choice.record;
  rec.chosen = name_of(choice.ranked[0]);
  rec.chosen_score = choice.scores[0];
  rec.runner_up.clear();
  rec.runner_up_score = 0;
  rec.runner_up_score_is_bound = false;
  if (choice.ranked.size() > 1) {
    rec.runner_up = name_of(choice.ranked[1]);
    rec.runner_up_score = choice.scores[1];
    rec.runner_up_score_is_bound = choice.bounds[1];
  }
}

}  // namespace

ModelChoice select_model(const Board& board, const Observations& obs, const CalibrateOptions& options,
                         const RequestSolve& solve) {
  const std::vector<Fold> folds = make_folds(obs);
  ModelChoice choice;
  Calibration::ModelSelection& rec = choice.record;
  rec.criterion = folds.empty() ? "too few views to hold any out: the first candidate that solves"
                  : folds.size() == 2 ? "held-out RMS px, 2 folds (even / odd views)"
                                      : "held-out RMS px, leave one view out";
  const bool judge_bow = options.select_board_warp;
  const bool bow_given = !judge_bow && options.board_warp;
  rec.board_warp_rule = judge_bow ? "held-out error" : bow_given ? "--board-warp" : "--flat-board";

  CalibrateOptions base = options;
  base.select_board_warp = false;
  base.board_warp = bow_given;
  base.loose = true;
  const double never = std::numeric_limits<double>::infinity();

  struct Scored {
    CalibrateOptions request;
    HeldOutScore score;
  };
  std::optional<Scored> best;
  std::vector<Scored> others;  // the other candidates that scored
  std::exception_ptr first_failure;
  for (const auto& [method, model] : auto_candidates()) {
    const auto& only = options.auto_models;  // --for
    if (!only.empty() && std::find(only.begin(), only.end(), model) == only.end()) continue;
    CalibrateOptions r = base;
    r.method = to_string(method);
    r.model = model;
    std::exception_ptr failure;
    std::optional<HeldOutScore> s;
    if (folds.empty()) {
      // Nothing to hold out: the first candidate that solves all the views.
      try {
        solve(obs, r);
        s = HeldOutScore{};
      } catch (const InputError&) {
        throw;
      } catch (const std::exception&) {
        failure = std::current_exception();
      }
    } else {
      s = score_on(board, folds, r, solve, best ? winning_sse(best->score) : never, &failure);
    }
    if (!s) {
      rec.skipped.push_back(name_of(r) + ": " + reason_of(failure));
      if (!first_failure) first_failure = failure;
      continue;
    }
    const Scored here{r, *s};
    if (!best || (!s->bound && s->sse < winning_sse(best->score))) {
      if (best) others.push_back(*best);
      best = here;
    } else {
      others.push_back(here);
    }
    if (folds.empty()) break;
  }
  if (!best) std::rethrow_exception(first_failure);
  std::stable_sort(others.begin(), others.end(),
                   [](const Scored& a, const Scored& b) { return a.score.score < b.score.score; });
  others.insert(others.begin(), *best);
  for (Scored& o : others) {
    o.request.loose = false;
    choice.ranked.push_back(o.request);
    choice.scores.push_back(o.score.score);
    choice.bounds.push_back(o.score.bound);
  }
  choice.request = choice.ranked[0];

  if (judge_bow && !folds.empty()) {
    CalibrateOptions bowed = best->request;
    bowed.board_warp = true;
    rec.flat_score = best->score.score;
    std::exception_ptr failure;
    const auto s = score_on(board, folds, bowed, solve, winning_sse(best->score), &failure);
    if (s) {
      rec.bowed_score = s->score;
      if (!s->bound && s->sse < winning_sse(best->score)) choice.request.board_warp = true;
    } else {
      rec.skipped.push_back(name_of(bowed) + " with the bow: " + reason_of(failure));
    }
  }
  rec.board_warp_estimated = choice.request.board_warp;
  name_choice(choice);
  return choice;
}

bool fall_back(ModelChoice& choice, const std::string& reason) {
  if (choice.ranked.size() < 2) return false;
  choice.record.skipped.push_back(name_of(choice.ranked[0]) + ": " + reason);
  const bool bow = choice.request.board_warp;
  choice.ranked.erase(choice.ranked.begin());
  choice.scores.erase(choice.scores.begin());
  choice.bounds.erase(choice.bounds.begin());
  choice.request = choice.ranked[0];
  choice.request.board_warp = bow;
  name_choice(choice);
  return true;
}

}  // namespace decal

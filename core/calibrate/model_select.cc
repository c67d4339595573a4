#include "core/calibrate/model_select.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/calibrate/calibrate.h"
#include "core/camera/registry.h"
#include "core/error.h"

namespace decal {

namespace {

struct Fold {
  Observations train, test;
  long test_corners = 0;
};

Observations subset(const Observations& obs, const std::vector<int>& views) {
  Observations o;
  o.width = obs.width;
  o.height = obs.height;
  for (int v : views) o.views.push_back(obs.views[v]);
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

// Score a request on the given folds (see held_out_score).
std::optional<HeldOutScore> score_on(const Board& board, const std::vector<Fold>& folds, const CalibrateOptions& request,
                                     const RequestSolve& solve, double give_up_sse, std::exception_ptr* failure) {
  HeldOutScore s;
  for (size_t f = 0; f < folds.size(); ++f) {
    try {
      const Calibration cal = solve(folds[f].train, request);
      const double rms = test_reprojection_rms(cal, board, folds[f].test);
      if (!std::isfinite(rms)) throw NumericalError("held-out error is not finite");
      s.sse += rms * rms * folds[f].test_corners;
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

}  // namespace

std::optional<HeldOutScore> held_out_score(const Board& board, const Observations& obs, const CalibrateOptions& request,
                                           const RequestSolve& solve, double give_up_sse, std::exception_ptr* failure) {
  const std::vector<Fold> folds = make_folds(obs);
  if (folds.empty()) throw InputError("held-out scoring needs at least 4 views");
  return score_on(board, folds, request, solve, give_up_sse, failure);
}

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
  std::optional<Scored> best, second;
  std::exception_ptr first_failure;
  for (const auto& [method, model] : auto_candidates()) {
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
      second = best;
      best = here;
    } else if (!second || s->score < second->score.score) {
      second = here;
    }
    if (folds.empty()) break;
  }
  if (!best) std::rethrow_exception(first_failure);
  rec.chosen = name_of(best->request);
  rec.chosen_score = best->score.score;
  if (second) {
    rec.runner_up = name_of(second->request);
    rec.runner_up_score = second->score.score;
    rec.runner_up_score_is_bound = second->score.bound;
  }
  choice.request = best->request;
  choice.request.loose = false;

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
  return choice;
}

}  // namespace decal

#include "core/calibrate/model_select.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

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

// One fold of one request: its held-out SSE, or why it failed.
struct FoldOutcome {
  bool done = false;
  double sse = 0;
  std::exception_ptr failure;
  bool input_error = false;  // the request itself is wrong: rethrown, not a property of the candidate
};

FoldOutcome solve_fold(const Board& board, const Fold& fold, const CalibrateOptions& request, const MemoSolve& solve,
                       SolveMemo& memo) {
  FoldOutcome out;
  out.done = true;
  try {
    const Calibration cal = solve(fold.train, request, &memo);
    out.sse = held_out_sse(cal, board, fold.test);
    if (!std::isfinite(out.sse)) throw NumericalError("held-out error is not finite");
  } catch (const InputError&) {
    out.failure = std::current_exception();
    out.input_error = true;
  } catch (...) {
    out.failure = std::current_exception();
  }
  return out;
}

enum class Resolved { Pending, Scored, Failed };

// A request's score from its folds' outcomes as the sequential rule makes it: the folds in
// order, stopping once the SSE passes give_up_sse (infinity: never). Pending when it needs a
// fold of index >= `limit` or one not done yet. Rethrows an InputError it reaches.
Resolved resolve(const std::vector<Fold>& folds, const std::vector<FoldOutcome>& outcomes, double give_up_sse,
                 size_t limit, HeldOutScore* s, std::exception_ptr* failure) {
  HeldOutScore score;
  for (size_t f = 0; f < folds.size(); ++f) {
    if (f >= limit || !outcomes[f].done) return Resolved::Pending;
    if (outcomes[f].failure) {
      if (outcomes[f].input_error) std::rethrow_exception(outcomes[f].failure);
      if (failure) *failure = outcomes[f].failure;
      return Resolved::Failed;
    }
    score.sse += outcomes[f].sse;
    score.corners += folds[f].test_corners;
    if (score.sse > give_up_sse && f + 1 < folds.size()) {
      score.bound = true;
      for (size_t g = f + 1; g < folds.size(); ++g) score.corners += folds[g].test_corners;
      break;
    }
  }
  score.score = std::sqrt(score.sse / std::max(1L, score.corners));
  if (s) *s = score;
  return Resolved::Scored;
}

// Runs run(i) for every i in [0, n) on up to the machine's cores, in order of i; a job is
// left out when needed(i), asked under the lock before it starts, says no. Whatever the
// threads' timing, the jobs the sequential rule reads are all run.
void run_jobs(size_t n, const std::function<void(size_t)>& run, const std::function<bool(size_t)>& needed,
              std::mutex& lock) {
  size_t next = 0;
  const auto worker = [&] {
    for (;;) {
      size_t i;
      {
        std::lock_guard<std::mutex> g(lock);
        do {
          if (next >= n) return;
          i = next++;
        } while (!needed(i));
      }
      run(i);
    }
  };
  const size_t threads = std::min<size_t>(n, std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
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
  return select_model(board, obs, options,
                      [&](const Observations& o, const CalibrateOptions& r, SolveMemo*) { return solve(o, r); });
}

ModelChoice select_model(const Board& board, const Observations& obs, const CalibrateOptions& options,
                         const MemoSolve& solve, const std::function<void()>& alongside) {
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

  std::vector<CalibrateOptions> requests;
  for (const auto& [method, model] : auto_candidates()) {
    const auto& only = options.auto_models;  // --for
    if (!only.empty() && std::find(only.begin(), only.end(), model) == only.end()) continue;
    CalibrateOptions r = base;
    r.method = to_string(method);
    r.model = model;
    requests.push_back(r);
  }
  const size_t nc = requests.size(), nf = folds.size();
  // Every candidate's folds run side by side; the choice is then made from their outcomes in
  // the candidates' order, as one after the other would make it.
  std::vector<std::vector<FoldOutcome>> outcomes(nc, std::vector<FoldOutcome>(nf));
  std::vector<std::vector<SolveMemo>> memos(nc, std::vector<SolveMemo>(nf));
  std::mutex lock;
  // The best score among candidates [0, c) and its index, or false while one is pending.
  const auto best_before = [&](size_t c, std::optional<HeldOutScore>& best, size_t& best_index) {
    best.reset();
    for (size_t k = 0; k < c; ++k) {
      HeldOutScore s;
      const Resolved r = resolve(folds, outcomes[k], best ? winning_sse(*best) : never, nf, &s, nullptr);
      if (r == Resolved::Pending) return false;
      if (r == Resolved::Scored && (!best || (!s.bound && s.sse < winning_sse(*best)))) {
        best = s;
        best_index = k;
      }
    }
    return true;
  };
  // The job after the folds' is `alongside`, when there is a core to spare for it.
  const size_t extra = alongside && !folds.empty() && std::thread::hardware_concurrency() > 1 ? 1 : 0;
  if (!folds.empty()) {
    run_jobs(
        nc * nf + extra,
        [&](size_t i) {
          if (i == nc * nf) {
            alongside();
            return;
          }
          FoldOutcome o = solve_fold(board, folds[i % nf], requests[i / nf], solve, memos[i / nf][i % nf]);
          std::lock_guard<std::mutex> g(lock);
          outcomes[i / nf][i % nf] = std::move(o);
        },
        [&](size_t i) {
          // Left out when the candidate's earlier folds already decide it (failed, or lost).
          const size_t c = i / nf, f = i % nf;
          if (f == 0 || i == nc * nf) return true;
          try {
            std::optional<HeldOutScore> best;
            size_t b = 0;
            if (!best_before(c, best, b)) return true;
            return resolve(folds, outcomes[c], best ? winning_sse(*best) : never, f, nullptr, nullptr) ==
                   Resolved::Pending;
          } catch (...) {
            return true;  // an InputError: rethrown when the choice is made
          }
        },
        lock);
  }

  struct Scored {
    CalibrateOptions request;
    HeldOutScore score;
  };
  std::optional<Scored> best;
  std::vector<Scored> others;  // the other candidates that scored
  std::exception_ptr first_failure;
  for (size_t c = 0; c < nc; ++c) {
    const CalibrateOptions& r = requests[c];
    std::exception_ptr failure;
    std::optional<HeldOutScore> s;
    if (folds.empty()) {
      // Nothing to hold out: the first candidate that solves all the views.
      try {
        solve(obs, r, nullptr);
        s = HeldOutScore{};
      } catch (const InputError&) {
        throw;
      } catch (const std::exception&) {
        failure = std::current_exception();
      }
    } else {
      HeldOutScore here;
      if (resolve(folds, outcomes[c], best ? winning_sse(best->score) : never, nf, &here, &failure) == Resolved::Scored)
        s = here;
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

  // Refinement of the winner (auto_refinement, method_policy.h): scored on the same folds, it
  // takes the choice only by kWinMargin; otherwise it leaves no trace, the screening's record
  // stays as it was.
  if (!folds.empty())
    if (const auto finer = auto_refinement(method_from_string(best->request.method), best->request.model);
        finer && (options.auto_models.empty() || std::find(options.auto_models.begin(), options.auto_models.end(),
                                                           *finer) != options.auto_models.end())) {
      CalibrateOptions r = best->request;
      r.model = *finer;
      std::vector<FoldOutcome> fine(nf);
      std::vector<SolveMemo> fine_memo(nf);
      run_jobs(
          nf,
          [&](size_t f) {
            FoldOutcome o = solve_fold(board, folds[f], r, solve, fine_memo[f]);
            std::lock_guard<std::mutex> g(lock);
            fine[f] = std::move(o);
          },
          [](size_t) { return true; }, lock);
      HeldOutScore s;
      if (resolve(folds, fine, winning_sse(best->score), nf, &s, nullptr) == Resolved::Scored && !s.bound &&
          s.sse < winning_sse(best->score)) {
        others.push_back(*best);
        best = Scored{r, s};
      }
    }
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
    // The chosen candidate's folds again with the bow (a decoupled solve starts from its flat
    // solve's steps 1-3, in the fold's memo), side by side.
    size_t bi = 0;
    while (bi < nc && !(requests[bi].method == best->request.method && requests[bi].model == best->request.model)) ++bi;
    std::vector<SolveMemo> no_memo(nf);
    std::vector<SolveMemo>& memo = bi < nc ? memos[bi] : no_memo;
    std::vector<FoldOutcome> bow_outcomes(nf);
    const double give_up = winning_sse(best->score);
    run_jobs(
        nf,
        [&](size_t f) {
          FoldOutcome o = solve_fold(board, folds[f], bowed, solve, memo[f]);
          std::lock_guard<std::mutex> g(lock);
          bow_outcomes[f] = std::move(o);
        },
        [&](size_t f) {
          try {
            return f == 0 || resolve(folds, bow_outcomes, give_up, f, nullptr, nullptr) == Resolved::Pending;
          } catch (...) {
            return true;
          }
        },
        lock);
    std::exception_ptr failure;
    HeldOutScore s;
    if (resolve(folds, bow_outcomes, give_up, nf, &s, &failure) == Resolved::Scored) {
      rec.bowed_score = s.score;
      if (!s.bound && s.sse < give_up) choice.request.board_warp = true;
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

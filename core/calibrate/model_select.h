// --model auto: which of auto_candidates() (core/camera/registry.h) calibrates these views,
// and whether the board's bow is worth estimating, judged by held-out error over views.
//
// Score of a request (method, model, bow): K-fold cross-validation over views. Each fold is
// solved on its training views and judged on its test views, each test pose by PnP with the
// intrinsics fixed (PnP on the corners' rays, then LM on the pixels); score = sqrt(sum of the folds' test SSE / test
// corners), px. Folds: two (even / odd views) from 8 views on, one per view (leave one out)
// for 4 to 7 views; below 4 views nothing can be held out and the first candidate that
// solves is taken. At most kMaxScreenedViews views, evenly spaced, are screened (the final
// fit uses them all), views of more than kThinAbove corners
// thinned to a quarter (even rows and columns).
// Cheap: the folds are solved loosely (no outlier rounds, LM stopped early), and a request
// whose test SSE after some folds already loses to the best complete one stops there (its
// score then a lower bound). Ties go to the earlier candidate: a later one wins only with a
// score kWinMargin below the best so far; the bow the same way against the flat board.
// A finer family of the winner (auto_refinement, core/calibrate/method_policy.h) is then scored on
// the same folds and takes the choice only by the same margin.
// A candidate that fails (a model that cannot hold corners past 90 degrees, a decoupled start
// that fails) is skipped with its reason; when all fail, the first one's error is thrown.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibrate/options.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct DecoupledStart;

inline constexpr int kMaxScreenedViews = 40;
inline constexpr int kThinAbove = 60;       // corners per view beyond which the screening thins them
inline constexpr double kWinMargin = 0.01;  // relative, on the score

// One solve of one request (options.method / model / board_warp / loose set), no outlier rounds.
using RequestSolve = std::function<Calibration(const Observations&, const CalibrateOptions&)>;

// What one screened request leaves for another on the same views: the decoupled method's
// steps 1-3 (core/calibrate/decoupled.h), which the bow does not change. One per candidate
// and fold; a solve may fill it and read it.
struct SolveMemo {
  std::shared_ptr<DecoupledStart> decoupled;
};
// A solve that may use `memo` (nullptr: none). The screening calls it from several threads at
// once, each call with its own memo: it must not touch shared state.
using MemoSolve = std::function<Calibration(const Observations&, const CalibrateOptions&, SolveMemo* memo)>;

struct ModelChoice {
  CalibrateOptions request;                 // the chosen method, model and bow (loose off)
  Calibration::ModelSelection record;       // for the YAML and the report
  // The candidates that scored, best first (request = ranked[0]), with their scores.
  std::vector<CalibrateOptions> ranked;
  std::vector<double> scores;
  std::vector<bool> bounds;
};

// When the chosen request fails on all the views (its final solve or checks): the next one
// of `ranked` becomes the choice (the bow as decided), the failed one goes to record.skipped with
// `reason`. False when none is left.
bool fall_back(ModelChoice& choice, const std::string& reason);

// Chooses among auto_candidates() (options.model == "auto"; the other fields as given) and
// decides the bow (options.select_board_warp; else options.board_warp as given).
// The candidates' folds run side by side on the machine's cores (std::thread); the choice is
// made from their outcomes in the candidates' order, so it and every score are those of one
// candidate after the other, whatever the threads' timing.
// `alongside`: the caller's work that does not depend on the choice, run on a spare core while
// the folds are solved (not at all on a single core).
ModelChoice select_model(const Board& board, const Observations& obs, const CalibrateOptions& options,
                         const MemoSolve& solve, const std::function<void()>& alongside = {});
ModelChoice select_model(const Board& board, const Observations& obs, const CalibrateOptions& options,
                         const RequestSolve& solve);

}  // namespace decal

// calibrate(): method dispatch (--model auto: core/calibrate/model_select.h chooses the
// request), outlier rejection around either method, and the fields of Calibration every
// method shares (timing, OpenCV fit). Zhang's method is here; the
// decoupled method is core/calibrate/decoupled.cc.
#include "core/calibrate/calibrate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <thread>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/coverage.h"
#include "core/calibrate/decoupled.h"
#include "core/calibrate/fisheye_fit.h"
#include "core/calibrate/fit_check.h"
#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/calibrate/opencv_fit.h"
#include "core/calibrate/model_select.h"
#include "core/calibrate/outliers.h"
#include "core/calibrate/uncertainty.h"
#include "core/solve/refine_lm.h"
#include "core/pinhole/board_match.h"
#include "core/pinhole/equidistant_start.h"
#include "core/pinhole/zhang.h"

namespace decal {

namespace {

// Zhang 2000 with the chosen radial model (Normalized domain, centre 0):
// closed form -> linear distortion guess -> LM on eq. 9 (skew included).
Calibration calibrate_zhang(const Board& board, const Observations& obs, cv::Size image_size,
                            const std::string& model_name, bool board_warp, bool loose) {
  auto model = make_distortion_model(model_name, {}, method_domain(Method::Zhang));
  const MethodPolicy& info = method_policy(model_name);
  ZhangInit init;
  if (info.equidistant_start) {
    init = equidistant_start(board, obs, image_size, *model);  // sets the model's parameters too
  } else {
    init = zhang_closed_form(board, obs);
    std::vector<int> free;
    const int linear = info.linear_guess_params;
    const int n_linear = linear >= 0 ? linear : static_cast<int>(model->params().size());
    for (int i = 0; i < n_linear; ++i) free.push_back(i);
    model->set_params(linear_distortion_guess(board, obs, init, *model, free));
  }
  Calibration cal;
  cal.camera.K = init.K;
  cal.poses = init.poses;
  LmOptions lo;
  lo.fix_skew = info.zero_skew;  // the start has skew 0
  if (loose) loosen(lo);
  BoardWarp warp = BoardWarp::for_board(board);
  if (board_warp) {
    lo.board_warp = &warp;
    lo.refine_board_warp = true;
  }
  const LmResult r = refine_lm(board, obs, cal.camera.K, model.get(), cal.poses, lo);
  cal.iterations = r.iterations;
  cal.sigma_fxfycxcy = intrinsic_sigmas(r);
  cal.board_warp = warp;
  cal.board_warp_refined = board_warp;
  cal.camera.distortion = std::shared_ptr<DistortionModel>(std::move(model));
  cal.method = to_string(Method::Zhang);
  for (const auto& v : obs.views) cal.image_names.push_back(v.name);
  echo_inputs(cal, board, image_size);
  fill_reprojection_stats(cal, board, obs);
  return cal;
}

// Garbage with a small RMS is still garbage: views that do not determine the camera (too
// few distinct board orientations: e.g. two of three boards parallel, at 1 px noise, gave
// fy = 6600 +- thousands, cx = -2344 at RMS 1.4 px) are refused on the final uncertainty:
// a 1-sigma of fx or fy above 10 % of it, of cx or cy above 10 % of the image.
void refuse_undetermined(const Calibration& cal, cv::Size image_size) {
  if (!cal.sigma_fxfycxcy) return;
  const cv::Vec4d& s = *cal.sigma_fxfycxcy;
  const bool bad = s[0] > 0.1 * cal.camera.K(0, 0) || s[1] > 0.1 * cal.camera.K(1, 1) || s[2] > 0.1 * image_size.width ||
                   s[3] > 0.1 * image_size.height || !(cal.camera.K(0, 0) > 0 && cal.camera.K(1, 1) > 0);
  if (!bad) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "fx %.1f +- %.1f, fy %.1f +- %.1f, cx %.1f +- %.1f, cy %.1f +- %.1f px", cal.camera.K(0, 0), s[0],
                cal.camera.K(1, 1), s[1], cal.camera.K(0, 2), s[2], cal.camera.K(1, 2), s[3]);
  throw NumericalError(std::string("the views do not determine the camera (") + buf +
                       "): too few distinct board orientations, or boards too small in the image");
}

// One solve of a request by its method (no outlier rounds).
Calibration solve_request(const Board& board, const Observations& obs, cv::Size image_size, const CalibrateOptions& o) {
  if (method_from_string(o.method) == Method::Zhang)
    return calibrate_zhang(board, obs, image_size, chosen_model(o), o.board_warp, o.loose);
  return calibrate_decoupled(board, obs, image_size, o);
}

}  // namespace

Calibration calibrate(const Board& board, const Observations& obs, cv::Size image_size,
                      const CalibrateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (image_size.width <= 0 || image_size.height <= 0) throw InputError("--image-size: must be positive");
  validate_options(options);
  refuse_board_mismatch(board, obs);
  const RequestSolve solve_one = [&](const Observations& o, const CalibrateOptions& r) {
    return solve_request(board, o, image_size, r);
  };
  // The screening's solves: a decoupled one keeps its steps 1-3 in the fold's memo, where the
  // same fold with the bow starts (the same numbers as solving it afresh).
  const MemoSolve screen_one = [&](const Observations& o, const CalibrateOptions& r, SolveMemo* memo) {
    if (!memo || method_from_string(r.method) != Method::Decoupled) return solve_request(board, o, image_size, r);
    if (!memo->decoupled || !memo->decoupled->serves(r))
      memo->decoupled = std::make_shared<DecoupledStart>(decoupled_start(board, o, image_size, r));
    return decoupled_finish(*memo->decoupled, board, o, image_size, r);
  };
  // --model auto: the data's choice of method, model and bow, then that request to the end.
  // On a spare core, while the folds are solved, the first decoupled candidate's steps 1-3 on
  // all the views (the same numbers as the final solve's own, which starts there when it is chosen).
  std::optional<ModelChoice> choice;
  std::shared_ptr<DecoupledStart> prefetched;
  if (is_auto_model(options)) {
    const auto prefetch = [&] {
      for (const auto& [method, model] : auto_candidates()) {
        if (method != Method::Decoupled) continue;
        CalibrateOptions r = options;
        r.method = to_string(method);
        r.model = model;
        r.select_board_warp = false;
        try {
          prefetched = std::make_shared<DecoupledStart>(decoupled_start(board, obs, image_size, r));
        } catch (...) {
          // the final solve meets the same failure itself, if it is chosen
        }
        return;
      }
    };
    choice = select_model(board, obs, options, screen_one, prefetch);
  }
  // --for: the choice without the restriction too, for what the restriction gave up.
  std::optional<ModelChoice> unrestricted;
  if (choice && !options.auto_models.empty()) {
    CalibrateOptions all = options;
    all.auto_models.clear();
    all.select_board_warp = false;  // the scores compared are the flat board's (chosen_score)
    unrestricted = select_model(board, obs, all, screen_one, {});
  }
  const auto finish = [&](const CalibrateOptions& request) {
    bool first = true;  // the outlier rounds' first solve is on obs itself
    const auto solve = [&](const Observations& o) {
      const bool all_views = first;
      first = false;
      if (all_views && prefetched && prefetched->serves(request))
        return decoupled_finish(*prefetched, board, o, image_size, request);
      return solve_one(o, request);
    };
    Calibration cal = request.reject_outliers ? solve_with_outlier_rejection(board, obs, solve) : solve(obs);
    refuse_undetermined(cal, image_size);
    refuse_unfollowed(cal, board, obs);
    return cal;
  };
  Calibration cal;
  std::exception_ptr first_failure;
  for (;;) {
    try {
      cal = finish(choice ? choice->request : options);
      break;
    } catch (const NumericalError& e) {
      // --model auto: the choice fails on all the views; the next candidate, else the first error
      if (!first_failure) first_failure = std::current_exception();
      if (!choice || !fall_back(*choice, e.what())) std::rethrow_exception(first_failure);
    }
  }
  const CalibrateOptions& request = choice ? choice->request : options;
  if (choice) cal.model_selection = choice->record;
  if (unrestricted) {
    cal.model_selection->unrestricted = unrestricted->record.chosen;
    cal.model_selection->unrestricted_score = unrestricted->record.chosen_score;
  }
  // The figures of the solution: the coverage (which the fisheye fit reads), then side by
  // side the OpenCV 8-vector (exact copy or fitted over the observed region) and the fisheye
  // fit on a second thread, and the projection uncertainty here. A failure is the one the
  // order opencv8, uncertainty, coverage, fisheye meets first.
  OpenCVFit fit;
  std::optional<Calibration::FisheyeFit> fisheye;
  std::exception_ptr opencv_error, uncertainty_error, coverage_error, fisheye_error;
  try {
    fill_coverage(cal, board, obs);
  } catch (...) {
    coverage_error = std::current_exception();
  }
  // The second thread's own copy, with its own model object (a model may cache in const calls).
  Calibration for_fits = cal;
  if (cal.camera.distortion) for_fits.camera.distortion = cal.camera.distortion->clone();
  std::thread side([&] {
    bool fitted = false;
    try {
      fit = fit_opencv8(for_fits, obs);
      fitted = true;
      if (!coverage_error) fisheye = fit_fisheye(for_fits, obs);
    } catch (...) {
      (fitted ? fisheye_error : opencv_error) = std::current_exception();
    }
  });
  try {
    fill_projection_uncertainty(cal, board, obs, request);
  } catch (...) {
    uncertainty_error = std::current_exception();
  }
  side.join();
  for (const auto& e : {opencv_error, uncertainty_error, coverage_error, fisheye_error})
    if (e) std::rethrow_exception(e);
  cal.opencv8 = fit.coeffs;
  cal.opencv_fit_rms_px = fit.rms_px;
  cal.opencv_fit_max_px = fit.max_px;
  cal.fisheye_fit = fisheye;
  cal.calibration_time = local_time_text();
  cal.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cal;
}

}  // namespace decal

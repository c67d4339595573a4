// calibrate(): method dispatch, outlier rejection around either method, and the fields of
// Calibration every method shares (timing, OpenCV fit). Zhang's method is here; the
// decoupled method is core/calibrate/decoupled.cc.
#include "core/calibrate/calibrate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/coverage.h"
#include "core/calibrate/decoupled.h"
#include "core/calibrate/fisheye_fit.h"
#include "core/calibrate/fit_check.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/calibrate/opencv_fit.h"
#include "core/calibrate/outliers.h"
#include "core/calibrate/uncertainty.h"
#include "core/camera/registry.h"
#include "core/solve/refine_lm.h"
#include "core/pinhole/board_match.h"
#include "core/pinhole/equidistant_start.h"
#include "core/pinhole/zhang.h"

namespace decal {

namespace {

// Zhang 2000 with the chosen radial model (Normalized domain, centre 0):
// closed form -> linear distortion guess -> LM on eq. 9 (skew included).
Calibration calibrate_zhang(const Board& board, const Observations& obs, cv::Size image_size,
                            const std::string& model_name, bool board_warp) {
  auto model = make_distortion_model(model_name, {}, method_domain(Method::Zhang));
  const ModelInfo& info = model_info(model_name);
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
  cal.K = init.K;
  cal.poses = init.poses;
  LmOptions lo;
  lo.fix_skew = info.zero_skew;  // the start has skew 0
  BoardWarp warp = BoardWarp::for_board(board);
  if (board_warp) {
    lo.board_warp = &warp;
    lo.refine_board_warp = true;
  }
  const LmResult r = refine_lm(board, obs, cal.K, model.get(), cal.poses, lo);
  cal.iterations = r.iterations;
  cal.sigma_fxfycxcy = intrinsic_sigmas(r);
  cal.board_warp = warp;
  cal.board_warp_refined = board_warp;
  cal.distortion = std::shared_ptr<DistortionModel>(std::move(model));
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
  const bool bad = s[0] > 0.1 * cal.K(0, 0) || s[1] > 0.1 * cal.K(1, 1) || s[2] > 0.1 * image_size.width ||
                   s[3] > 0.1 * image_size.height || !(cal.K(0, 0) > 0 && cal.K(1, 1) > 0);
  if (!bad) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "fx %.1f +- %.1f, fy %.1f +- %.1f, cx %.1f +- %.1f, cy %.1f +- %.1f px", cal.K(0, 0), s[0],
                cal.K(1, 1), s[1], cal.K(0, 2), s[2], cal.K(1, 2), s[3]);
  throw NumericalError(std::string("the views do not determine the camera (") + buf +
                       "): too few distinct board orientations, or boards too small in the image");
}

}  // namespace

Calibration calibrate(const Board& board, const Observations& obs, cv::Size image_size,
                      const CalibrateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (image_size.width <= 0 || image_size.height <= 0) throw InputError("--image-size: must be positive");
  validate_options(options);
  const std::string model = chosen_model(options);
  std::function<Calibration(const Observations&)> solve;
  if (method_from_string(options.method) == Method::Zhang)
    solve = [&](const Observations& o) { return calibrate_zhang(board, o, image_size, model, options.board_warp); };
  else
    solve = [&](const Observations& o) { return calibrate_decoupled(board, o, image_size, options); };
  refuse_board_mismatch(board, obs);
  Calibration cal = options.reject_outliers ? solve_with_outlier_rejection(board, obs, solve) : solve(obs);
  refuse_undetermined(cal, image_size);
  refuse_unfollowed(cal, board, obs);
  // The OpenCV 8-vector (exact copy or fitted over the observed region).
  const OpenCVFit fit = fit_opencv8(cal, obs);
  cal.opencv8 = fit.coeffs;
  cal.opencv_fit_rms_px = fit.rms_px;
  cal.opencv_fit_max_px = fit.max_px;
  fill_projection_uncertainty(cal, board, obs, options);
  fill_coverage(cal, board, obs);
  cal.fisheye_fit = fit_fisheye(cal, obs);
  cal.calibration_time = local_time_text();
  cal.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cal;
}

}  // namespace decal

#include "core/calibrate/decoupled.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/correction/paper.h"
#include "core/correction/projective.h"
#include "core/solve/distortion_fit.h"
#include "core/error.h"
#include "core/camera/registry.h"
#include "core/solve/refine_lm.h"
#include "core/pinhole/zhang.h"

namespace decal {

DecoupledStart decoupled_start(const Board& board, const Observations& obs, cv::Size image_size,
                               const CalibrateOptions& options) {
  DecoupledStart st;
  st.options = options;
  DecoupledExtras& ex = st.extras;
  Calibration& cal = st.cal;
  if (obs.views.size() < 3) throw NumericalError("decoupled calibration needs at least 3 views");

  // 1. Correction.
  cv::Point2d centre = image_centre(image_size);
  std::shared_ptr<DistortionModel> correction_model;
  if (options.correction == "projective") {
    ProjectiveOptions po;
    po.focal_weight = options.focal_weight;
    ProjectiveCorrection pc = correct_projective(board, obs, image_size, po);
    for (const auto& w : pc.warnings) ex.warnings.push_back(w);
    ex.corrected = pc.corrected;
    correction_model = pc.model;
    centre = pc.model->centre();
    cal.correction = pc.stats;
  } else {
    PaperCorrectionOptions po;
    po.cai_deg = options.cai_deg;
    po.focal_px = options.focal_px;
    PaperCorrection pc = correct_paper(board, obs, image_size, po);
    ex.corrected = pc.corrected;
    for (const auto& w : pc.warnings) ex.warnings.push_back(w);
    cal.correction = pc.stats;
  }
  ex.correction_model = correction_model;
  // The corners the correction could not place (projective: beyond the map's reach, e.g.
  // incidence near 90 deg) are left out of every later step.
  st.used = obs;
  Observations& used = st.used;
  int excluded = 0;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      if (obs.views[v].present(i) && !(ex.corrected.views[v].weights[i] > 0)) {
        used.views[v].weights[i] = 0.0;
        ++excluded;
      }
  for (size_t v = 0; v < used.views.size(); ++v) {
    int rows_seen = 0, cols_seen = 0;
    std::vector<int> per_row(board.height, 0), per_col(board.width, 0);
    for (int i = 0; i < board.size(); ++i)
      if (used.views[v].present(i)) { ++per_row[i / board.width]; ++per_col[i % board.width]; }
    for (int n : per_row) rows_seen += n > 0;
    for (int n : per_col) cols_seen += n > 0;
    if (used.views[v].count_present() < 8 || rows_seen < 2 || cols_seen < 2)
      throw NumericalError("view '" + used.views[v].name + "': only " + std::to_string(used.views[v].count_present()) +
                           " of its corners can be placed by the distortion map (incidence near 90 deg); "
                           "remove this view");
  }
  if (excluded)
    ex.warnings.push_back(std::to_string(excluded) +
                          " corners left out: the distortion map cannot place them (incidence near 90 deg)");

  // 2. Distortion model fit q_d -> q_o.
  const ModelInfo& info = model_info(chosen_model(options));
  const MethodPolicy& policy = method_policy(info.name);
  std::unique_ptr<DistortionModel> start = make_distortion_model(info.name, {}, method_domain(Method::Decoupled), centre);
  // A fit of the correction's own family starts from the correction's map, with as many
  // coefficients as the correction's BIC choice kept.
  if (correction_model && correction_model->name() == start->name() &&
      start->accepts_param_count(correction_model->params().size()))
    start->set_params(correction_model->params());
  std::vector<cv::Point2d> q_d, q_o;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      if (used.views[v].present(i)) {
        q_d.push_back(used.views[v].points[i]);
        q_o.push_back(ex.corrected.views[v].points[i]);
      }
  DistortionFitOptions fo;
  fo.fit_centre = policy.fit_centre;
  DistortionFitResult fit = fit_distortion(*start, q_d, q_o, image_size, fo);
  if (!fit.warning.empty()) ex.warnings.push_back(fit.warning);
  ex.fit_rms_px = fit.rms_px;
  ex.fit_max_px = fit.max_px;

  // 3. Zhang's pin-hole on the corrected points, zero skew, then LM on q_o alone.
  ZhangInit zi = zhang_closed_form(board, ex.corrected);
  cv::Matx33d K = zi.K;
  K(0, 1) = 0.0;
  std::vector<Pose> poses = zi.poses;
  for (size_t v = 0; v < poses.size(); ++v) poses[v] = pose_from_homography(K, zi.homographies[v]);
  LmOptions pin;
  pin.fix_skew = true;
  if (options.loose) loosen(pin);
  LmResult pr = refine_lm(board, ex.corrected, K, nullptr, poses, pin);
  ex.pinhole_rms_px = std::sqrt(pr.final_cost / std::max(1, int(q_d.size())));
  cal.iterations = pr.iterations;
  st.K = K;
  st.poses = poses;
  st.model = fit.model;
  return st;
}

bool DecoupledStart::serves(const CalibrateOptions& o) const {
  return o.method == options.method && o.correction == options.correction && o.model == options.model &&
         o.refine == options.refine && o.cai_deg == options.cai_deg && o.focal_px == options.focal_px &&
         o.focal_weight == options.focal_weight && o.loose == options.loose;
}

Calibration decoupled_finish(const DecoupledStart& st, const Board& board, const Observations& obs, cv::Size image_size,
                             const CalibrateOptions& options, DecoupledExtras* extras) {
  if (!st.serves(options)) throw std::logic_error("decoupled_finish: the start was made for other options");
  DecoupledExtras local;
  DecoupledExtras& ex = extras ? *extras : local;
  ex = st.extras;
  Calibration cal = st.cal;
  const Observations& used = st.used;
  const MethodPolicy& policy = method_policy(model_info(chosen_model(options)).name);
  cv::Matx33d K = st.K;
  std::vector<Pose> poses = st.poses;
  // 4. Optional joint refinement on the detected points (on a copy of the fitted model: the
  // start may serve several finishes).
  std::shared_ptr<DistortionModel> model(st.model->clone());
  if (options.refine) {
    LmOptions jo;
    jo.fix_skew = true;
    if (options.loose) loosen(jo);
    if (!policy.refine_jointly) {
      // The map stays as fitted; K and the poses are refined through it.
      jo.refine_centre = false;
      for (int k = 0; k < static_cast<int>(model->params().size()); ++k) jo.fixed_params.push_back(k);
    } else {
      jo.refine_centre = policy.fit_centre;
    }
    BoardWarp warp = BoardWarp::for_board(board);
    if (options.board_warp) {
      jo.board_warp = &warp;
      jo.refine_board_warp = true;
    }
    LmResult jr = refine_lm(board, used, K, model.get(), poses, jo);
    cal.iterations = jr.iterations;
    cal.sigma_fxfycxcy = intrinsic_sigmas(jr);
    cal.board_warp = warp;
    cal.board_warp_refined = options.board_warp;
  }

  // 5. Fill the calibration; reprojection error eq. 36.
  echo_inputs(cal, board, image_size);
  cal.method = to_string(Method::Decoupled);
  cal.camera.K = K;
  cal.camera.distortion = model;
  cal.poses = poses;
  for (const auto& v : obs.views) cal.image_names.push_back(v.name);
  fill_reprojection_stats(cal, board, used);  // eq. 36

  cal.warnings = ex.warnings;  // printed once by calibrate(), not once per outlier round
  return cal;
}

Calibration calibrate_decoupled(const Board& board, const Observations& obs, cv::Size image_size,
                                const CalibrateOptions& options, DecoupledExtras* extras) {
  return decoupled_finish(decoupled_start(board, obs, image_size, options), board, obs, image_size, options, extras);
}

}  // namespace decal

#include "tool/calibrate_report.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace decal::tool {

namespace {
using Json = nlohmann::ordered_json;

template <int N>
Json array_of(const cv::Vec<double, N>& v) {
  return Json(std::vector<double>(v.val, v.val + N));
}
}  // namespace

std::string format_calibrate_report_json(const Calibration& cal) {
  Json o;
  o["command"] = "calibrate";
  o["decal_version"] = DECAL_VERSION;
  o["method"] = cal.method;
  o["calibration_time"] = cal.calibration_time;
  o["image_width"] = cal.camera.image_width;
  o["image_height"] = cal.camera.image_height;
  o["board_width"] = cal.board_width;
  o["board_height"] = cal.board_height;
  o["square_size"] = cal.square_size;
  o["length_unit"] = cal.length_unit;
  o["nr_of_frames"] = cal.poses.size();
  o["camera_matrix"] = std::vector<double>(cal.camera.K.val, cal.camera.K.val + 9);
  o["fx"] = cal.camera.K(0, 0);
  o["fy"] = cal.camera.K(1, 1);
  o["cx"] = cal.camera.K(0, 2);
  o["cy"] = cal.camera.K(1, 2);
  o["skew"] = cal.camera.K(0, 1);
  if (cal.camera.distortion) {
    o["distortion_model"] = cal.camera.distortion->name();
    o["distortion_domain"] = to_string(cal.camera.distortion->domain());
    o["distortion_params"] = cal.camera.distortion->params();
    const cv::Point2d c = cal.camera.distortion->centre();
    o["distortion_center"] = cal.camera.distortion->has_centre() ? Json{c.x, c.y} : Json();
  } else {
    o["distortion_model"] = nullptr;
    o["distortion_domain"] = nullptr;
    o["distortion_params"] = Json::array();
    o["distortion_center"] = nullptr;
  }
  o["distortion_coefficients"] = cal.opencv8;
  o["opencv_fit_rms_px"] = cal.opencv_fit_rms_px;
  o["opencv_fit_max_px"] = cal.opencv_fit_max_px;
  if (const auto& f = cal.fisheye_fit) {
    o["fisheye_camera_matrix"] = {f->K(0, 0), f->K(0, 1), f->K(0, 2), f->K(1, 0), f->K(1, 1), f->K(1, 2), 0.0, 0.0, 1.0};
    o["fisheye_distortion_coefficients"] = f->D;
    o["fisheye_fit_rms_px"] = f->rms_px;
    o["fisheye_fit_max_px"] = f->max_px;
  }
  o["avg_reprojection_error"] = cal.rms;
  o["used_points"] = cal.used_points;
  o["test_reprojection_error"] = cal.test_rms ? Json(*cal.test_rms) : Json();
  o["test_reprojection_error_all"] = cal.test_rms_all ? Json(*cal.test_rms_all) : Json();
  o["test_outliers"] = cal.test_outliers ? Json(*cal.test_outliers) : Json();
  if (const auto& x = cal.cross_validation)
    o["cross_validation"] = {{"halves_diff_rms_px", x->halves_diff_rms_px},
                             {"halves_diff_max_px", x->halves_diff_max_px},
                             {"heldout_rms_px", x->heldout_rms_px}};
  else
    o["cross_validation"] = nullptr;
  o["board_warp"] = cal.board_warp_refined ? Json{cal.board_warp.kx, cal.board_warp.ky} : Json();
  if (const auto& sel = cal.model_selection) {  // --model auto only
    Json m = {{"criterion", sel->criterion}, {"chosen", sel->chosen}, {"chosen_score", sel->chosen_score}};
    m["runner_up"] = sel->runner_up.empty() ? Json() : Json(sel->runner_up);
    m["runner_up_score"] = sel->runner_up.empty() ? Json() : Json(sel->runner_up_score);
    m["runner_up_score_is_bound"] = sel->runner_up_score_is_bound;
    m["board_warp_estimated"] = sel->board_warp_estimated;
    m["board_warp_rule"] = sel->board_warp_rule;
    m["flat_score"] = sel->flat_score ? Json(*sel->flat_score) : Json();
    m["bowed_score"] = sel->bowed_score ? Json(*sel->bowed_score) : Json();
    m["skipped"] = sel->skipped;
    o["model_selection"] = m;
  }
  o["sigma_fx_fy_cx_cy"] = cal.sigma_fxfycxcy ? array_of(*cal.sigma_fxfycxcy) : Json();
  o["projection_uncertainty_px"] = cal.projection_uncertainty_px ? array_of(*cal.projection_uncertainty_px) : Json();
  if (cal.uncertainty_map) {
    const Calibration::UncertaintyMap& m = *cal.uncertainty_map;
    Json rows = Json::array(), region = Json::array();
    for (int j = 0; j < m.ny; ++j)
      rows.push_back(std::vector<double>(m.sigma_px.begin() + j * m.nx, m.sigma_px.begin() + (j + 1) * m.nx));
    for (const cv::Point2d& p : m.valid_region) region.push_back({p.x, p.y});
    o["uncertainty_map"] = {{"nx", m.nx}, {"ny", m.ny}, {"noise_px", m.noise_px}, {"sigma_px", rows},
                            {"valid_intrinsics_region", region}};
  } else {
    o["uncertainty_map"] = nullptr;
  }
  o["imager_coverage"] = cal.imager_coverage ? Json(*cal.imager_coverage) : Json();
  o["incidence_range_deg"] = cal.incidence_range_deg ? array_of(*cal.incidence_range_deg) : Json();
  Json views = Json::array();
  for (size_t v = 0; v < cal.poses.size(); ++v) {
    Json view;
    view["image"] = v < cal.image_names.size() ? cal.image_names[v] : "";
    view["rms_px"] = v < cal.per_view_rms.size() ? cal.per_view_rms[v] : NAN;
    view["outliers"] = v < cal.per_view_outliers.size() ? cal.per_view_outliers[v] : 0;
    view["rvec"] = array_of(cal.poses[v].rvec);
    view["tvec"] = array_of(cal.poses[v].tvec);
    views.push_back(view);
  }
  o["views"] = views;
  if (cal.correction) {
    const CorrectionStats& c = *cal.correction;
    o["correction"] = {{"kind", c.kind},
                       {"cai_radius_px", c.cai_radius_px},
                       {"cai_points", c.cai_points},
                       {"moved_points", c.moved_points},
                       {"objective_before", c.objective_before},
                       {"objective_after", c.objective_after},
                       {"iterations", c.iterations}};
  } else {
    o["correction"] = nullptr;
  }
  o["iterations"] = cal.iterations;
  o["seconds"] = cal.seconds;
  return o.dump(2) + "\n";
}

}  // namespace decal::tool

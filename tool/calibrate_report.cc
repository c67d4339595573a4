#include "tool/calibrate_report.h"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include "core/camera/figures.h"

namespace decal::tool {

namespace {
using Json = nlohmann::ordered_json;

template <int N>
Json array_of(const cv::Vec<double, N>& v) {
  return Json(std::vector<double>(v.val, v.val + N));
}

Json json_of(const Figure& f, const FigureValue& v) {
  switch (f.kind) {
    case FigureKind::real: return v[0];
    case FigureKind::count: return static_cast<int>(v[0]);
    case FigureKind::vector: break;
  }
  return v;
}

}  // namespace

void put_figures_json(Json& o, const CalibrationFigures& figures, FigureSection section) {
  for (const FigureRun& run : figure_runs(section, kJsonReport)) {
    if (!run.group) {
      const Figure& f = *run.rows.front();
      const auto v = f.get(figures);
      o[f.key] = v ? json_of(f, *v) : Json();
      continue;
    }
    if (!run.rows.front()->get(figures)) {
      o[run.group] = nullptr;
      continue;
    }
    Json g;
    for (const Figure* f : run.rows) g[f->key] = json_of(*f, f->get(figures).value());
    if (const std::string why = group_failure(figures, run.group); !why.empty()) g["failure"] = why;
    o[run.group] = g;
  }
}

double valid_region_fraction(const Calibration& cal) {
  if (!cal.uncertainty_map || cal.uncertainty_map->valid_region.size() < 4) return 0;
  const double image_area = double(cal.camera.image_width) * cal.camera.image_height;
  std::vector<cv::Point2f> polygon;
  for (const cv::Point2d& p : cal.uncertainty_map->valid_region) polygon.emplace_back(float(p.x), float(p.y));
  return image_area > 0 ? cv::contourArea(polygon) / image_area : 0;
}

std::string format_gate_figures(const Calibration& cal) {
  std::string out;
  char buf[320];
  if (cal.projection_uncertainty_px && cal.uncertainty_map) {
    const cv::Vec3d& u = *cal.projection_uncertainty_px;
    const Calibration::UncertaintyMap& m = *cal.uncertainty_map;
    int no_projection = 0;
    for (double s : m.sigma_px) no_projection += !std::isfinite(s);
    std::snprintf(buf, sizeof buf,
                  "projection uncertainty: median %.4f px (centre %.4f, max %.4f) over the observed region; "
                  "valid-intrinsics region %.1f %% of the image (1-sigma < noise %.4f px)",
                  u[1], u[0], u[2], 100 * valid_region_fraction(cal), m.noise_px);
    out += buf;
    if (no_projection > 0) {
      std::snprintf(buf, sizeof buf, "; no projection at %d of %zu grid points", no_projection, m.sigma_px.size());
      out += buf;
    }
    out += "\n";
  } else {
    out += "projection uncertainty: not computed\n";
  }
  if (cal.imager_coverage && cal.incidence_range_deg) {
    std::snprintf(buf, sizeof buf, "coverage: imager %.2f of the cells with a projection, incidence %.1f to %.1f deg\n",
                  *cal.imager_coverage, (*cal.incidence_range_deg)[0], (*cal.incidence_range_deg)[1]);
    out += buf;
  } else {
    out += "coverage: not computed\n";
  }
  if (cal.cross_validation && !cal.cross_validation->failure.empty())
    out += "cross-validation failed: " + cal.cross_validation->failure + "\n";
  return out;
}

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
  put_figures_json(o, cal, FigureSection::opencv_fit);
  if (const auto& f = cal.fisheye_fit) {
    o["fisheye_camera_matrix"] = {f->K(0, 0), f->K(0, 1), f->K(0, 2), f->K(1, 0), f->K(1, 1), f->K(1, 2), 0.0, 0.0, 1.0};
    o["fisheye_distortion_coefficients"] = f->D;
    o["fisheye_fit_rms_px"] = f->rms_px;
    o["fisheye_fit_max_px"] = f->max_px;
  }
  put_figures_json(o, cal, FigureSection::reprojection);
  put_figures_json(o, cal, FigureSection::held_out);
  put_figures_json(o, cal, FigureSection::board);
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
    if (!sel->for_consumers.empty()) {
      m["for"] = sel->for_consumers;
      m["unrestricted_choice"] = sel->unrestricted;
      m["unrestricted_score"] = sel->unrestricted_score;
      m["held_out_given_up_px"] = sel->chosen_score - sel->unrestricted_score;
    }
    o["model_selection"] = m;
  }
  put_figures_json(o, cal, FigureSection::uncertainty);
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
  put_figures_json(o, cal, FigureSection::coverage);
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
  put_figures_json(o, cal, FigureSection::solver);
  return o.dump(2) + "\n";
}

}  // namespace decal::tool

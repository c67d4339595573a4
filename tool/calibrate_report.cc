#include "tool/calibrate_report.h"

#include <cmath>
#include <cstdio>

namespace decal::tool {





namespace {
template <class Seq>
std::string json_array(const Seq& values) {
  std::string out = "[";
  bool first = true;
  for (double v : values) {
    out += (first ? "" : ", ") + json_number(v);
    first = false;
  }
  return out + "]";
}

struct Obj {
  std::string text = "{";
  bool first = true;
  Obj& add(const std::string& key, const std::string& raw) {
    text += (first ? "\n  " : ",\n  ") + json_string(key) + ": " + raw;
    first = false;
    return *this;
  }
  Obj& num(const std::string& key, double v) { return add(key, json_number(v)); }
  Obj& str(const std::string& key, const std::string& v) { return add(key, json_string(v)); }
  std::string close() { return text + "\n}"; }
};
}  // namespace

std::string format_calibrate_report_json(const Calibration& cal) {
  Obj o;
  o.str("command", "calibrate").str("decal_version", DECAL_VERSION).str("method", cal.method);
  o.str("calibration_time", cal.calibration_time);
  o.num("image_width", cal.image_width).num("image_height", cal.image_height);
  o.num("board_width", cal.board_width).num("board_height", cal.board_height);
  o.num("square_size", cal.square_size).str("length_unit", cal.length_unit);
  o.num("nr_of_frames", static_cast<double>(cal.poses.size()));
  std::vector<double> K(cal.K.val, cal.K.val + 9);
  o.add("camera_matrix", json_array(K));
  o.num("fx", cal.K(0, 0)).num("fy", cal.K(1, 1)).num("cx", cal.K(0, 2)).num("cy", cal.K(1, 2)).num("skew", cal.K(0, 1));
  if (cal.distortion) {
    o.str("distortion_model", cal.distortion->name());
    o.str("distortion_domain", to_string(cal.distortion->domain()));
    o.add("distortion_params", json_array(cal.distortion->params()));
    const cv::Point2d c = cal.distortion->centre();
    o.add("distortion_center", cal.distortion->has_centre() ? json_array(std::vector<double>{c.x, c.y}) : "null");
  } else {
    o.add("distortion_model", "null").add("distortion_domain", "null").add("distortion_params", "[]");
    o.add("distortion_center", "null");
  }
  o.add("distortion_coefficients", json_array(cal.opencv8));
  o.num("opencv_fit_rms_px", cal.opencv_fit_rms_px).num("opencv_fit_max_px", cal.opencv_fit_max_px);
  o.num("avg_reprojection_error", cal.rms).num("used_points", cal.used_points);
  o.add("test_reprojection_error", cal.test_rms ? json_number(*cal.test_rms) : "null");
  o.add("board_warp", cal.board_warp_refined ? json_array(std::vector<double>{cal.board_warp.kx, cal.board_warp.ky}) : "null");
  o.add("sigma_fx_fy_cx_cy", cal.sigma_fxfycxcy ? json_array(std::vector<double>(cal.sigma_fxfycxcy->val,
                                                                                  cal.sigma_fxfycxcy->val + 4))
                                                : "null");
  std::string views = "[";
  for (size_t v = 0; v < cal.poses.size(); ++v) {
    views += v ? ",\n    " : "\n    ";
    views += "{\"image\": " + json_string(v < cal.image_names.size() ? cal.image_names[v] : "");
    views += ", \"rms_px\": " + json_number(v < cal.per_view_rms.size() ? cal.per_view_rms[v] : NAN);
    views += ", \"outliers\": " + json_number(v < cal.per_view_outliers.size() ? cal.per_view_outliers[v] : 0);
    views += ", \"rvec\": " + json_array(std::vector<double>(cal.poses[v].rvec.val, cal.poses[v].rvec.val + 3));
    views += ", \"tvec\": " + json_array(std::vector<double>(cal.poses[v].tvec.val, cal.poses[v].tvec.val + 3)) + "}";
  }
  o.add("views", views + (cal.poses.empty() ? "]" : "\n  ]"));
  if (cal.correction) {
    const CorrectionStats& c = *cal.correction;
    o.add("correction", "{\"kind\": " + json_string(c.kind) + ", \"cai_radius_px\": " + json_number(c.cai_radius_px) +
                            ", \"cai_points\": " + json_number(c.cai_points) + ", \"moved_points\": " +
                            json_number(c.moved_points) + ", \"objective_before\": " + json_number(c.objective_before) +
                            ", \"objective_after\": " + json_number(c.objective_after) +
                            ", \"iterations\": " + json_number(c.iterations) + "}");
  } else {
    o.add("correction", "null");
  }
  o.num("iterations", cal.iterations).num("seconds", cal.seconds);
  return o.close() + "\n";
}

}  // namespace decal::tool

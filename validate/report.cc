// JSON report and one-line summary of decal validate.
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "validate/validate.h"

namespace decal::validate {
namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

// nlohmann writes non-finite numbers as null, as JSON has no NaN.
template <typename T>
Json opt(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}
Json vec4(const cv::Vec4d& v) { return Json::array({v[0], v[1], v[2], v[3]}); }

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string format_validation_json(const ValidationResult& r) {
  const cv::Vec4d d = r.calib_fxycxy - r.mrcal_fxycxy;
  Json o;
  o["imager_diff_rms_px"] = r.imager.rms;
  o["imager_diff_max_px"] = r.imager.max;
  o["observed_diff_rms_px"] = r.observed.rms;
  o["observed_diff_max_px"] = r.observed.max;
  o["decal_rms_px"] = opt(r.decal_rms_px);
  o["mrcal_rms_px"] = opt(r.mrcal_rms_px);
  o["mrcal_lensmodel"] = r.mrcal_lensmodel;
  o["delta_fx"] = d[0];
  o["delta_fy"] = d[1];
  o["delta_cx"] = d[2];
  o["delta_cy"] = d[3];
  o["tolerance_px"] = r.tolerance_px;
  o["verdict"] = r.pass ? "pass" : "fail";
  // Details
  o["calib"] = r.calib_path;
  o["calib_lensmodel"] = r.calib_lensmodel;
  o["calib_fxycxy"] = vec4(r.calib_fxycxy);
  o["mrcal_fxycxy"] = vec4(r.mrcal_fxycxy);
  o["mrcal_source"] = r.mrcal_source;
  o["mrcal_command"] = r.mrcal_command;
  o["mrcal_reported_rms_px"] = opt(r.mrcal_reported_rms_px);
  o["mrcal_inliers"] = opt(r.mrcal_inliers);
  o["mrcal_outliers"] = opt(r.mrcal_outliers);
  o["mrcal_calobject_warp_mm"] = r.mrcal_calobject_warp_mm
                                     ? Json::array({(*r.mrcal_calobject_warp_mm)[0], (*r.mrcal_calobject_warp_mm)[1]})
                                     : Json(nullptr);
  o["mrcal_flat_board"] = r.mrcal_flat_board;
  o["rms_definition"] = "sqrt(sum |e|^2 / N) over the N corners each fit used, e the 2-D pixel error";
  o["image_width"] = r.image_size.width;
  o["image_height"] = r.image_size.height;
  o["views"] = r.views;
  o["corners"] = r.corners;
  o["grid"] = Json::array({r.imager_diff.grid.nw, r.imager_diff.grid.nh});
  o["focus_center"] = Json::array({r.imager_diff.focus_center.x, r.imager_diff.focus_center.y});
  o["focus_radius_px"] = r.imager_diff.focus_radius;
  o["imager_fit_cells"] = r.imager_diff.fit_cells;
  o["imager_cells"] = r.imager.cells;
  o["imager_missing_cells"] = r.imager.missing;
  o["imager_implied_rotation_deg"] = r.imager_diff.rotation_deg();
  o["observed_fit_cells"] = r.observed_diff.fit_cells;
  o["observed_cells"] = r.observed.cells;
  o["observed_missing_cells"] = r.observed.missing;
  o["observed_area_fraction"] = r.region.area_px2() / (static_cast<double>(r.image_size.width) * r.image_size.height);
  o["observed_implied_rotation_deg"] = r.observed_diff.rotation_deg();
  o["plots"] = r.plots;
  o["notes"] = r.notes;
  // Paths and notes may hold any bytes: invalid UTF-8 becomes U+FFFD instead of an exception.
  return o.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string summary_line(const ValidationResult& r) {
  const cv::Vec4d d = r.calib_fxycxy - r.mrcal_fxycxy;
  std::ostringstream o;
  o << "validate: " << (r.pass ? "PASS" : "FAIL") << "  observed-region diff RMS " << fixed(r.observed.rms, 3)
    << " px (max " << fixed(r.observed.max, 3) << ") " << (r.pass ? "<=" : ">") << " tolerance "
    << fixed(r.tolerance_px, 3) << " px; whole imager RMS " << fixed(r.imager.rms, 3) << " px (max "
    << fixed(r.imager.max, 3) << "); vs " << r.mrcal_lensmodel << "; dfx " << fixed(d[0], 2) << " dfy "
    << fixed(d[1], 2) << " dcx " << fixed(d[2], 2) << " dcy " << fixed(d[3], 2) << " px; fit RMS decal "
    << (r.decal_rms_px ? fixed(*r.decal_rms_px, 3) : "n/a") << " mrcal "
    << (r.mrcal_rms_px ? fixed(*r.mrcal_rms_px, 3) : "n/a") << " px";
  if (r.mrcal_calobject_warp_mm) o << "; mrcal board bow " << fixed(cv::norm(*r.mrcal_calobject_warp_mm), 2) << " mm";
  return o.str();
}

}  // namespace decal::validate

// JSON report and one-line summary of decal validate (keys: issue 6).
#include <cmath>

#include "core/io/json.h"
#include <cstdio>
#include <sstream>

#include "validate/validate.h"

namespace decal::validate {
namespace {

std::string num(double v) { return json_number(v); }
std::string num(const std::optional<double>& v) { return v ? num(*v) : "null"; }
std::string num(const std::optional<int>& v) { return v ? std::to_string(*v) : "null"; }

std::string str(const std::string& s) { return json_string(s); }

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string format_validation_json(const ValidationResult& r) {
  std::ostringstream o;
  const cv::Vec4d d = r.calib_fxycxy - r.mrcal_fxycxy;
  o << "{\n";
  o << "  \"imager_diff_rms_px\": " << num(r.imager.rms) << ",\n";
  o << "  \"imager_diff_max_px\": " << num(r.imager.max) << ",\n";
  o << "  \"observed_diff_rms_px\": " << num(r.observed.rms) << ",\n";
  o << "  \"observed_diff_max_px\": " << num(r.observed.max) << ",\n";
  o << "  \"decal_rms_px\": " << num(r.decal_rms_px) << ",\n";
  o << "  \"mrcal_rms_px\": " << num(r.mrcal_rms_px) << ",\n";
  o << "  \"mrcal_lensmodel\": " << str(r.mrcal_lensmodel) << ",\n";
  o << "  \"delta_fx\": " << num(d[0]) << ",\n";
  o << "  \"delta_fy\": " << num(d[1]) << ",\n";
  o << "  \"delta_cx\": " << num(d[2]) << ",\n";
  o << "  \"delta_cy\": " << num(d[3]) << ",\n";
  o << "  \"tolerance_px\": " << num(r.tolerance_px) << ",\n";
  o << "  \"verdict\": " << str(r.pass ? "pass" : "fail") << ",\n";
  // Details
  o << "  \"calib\": " << str(r.calib_path) << ",\n";
  o << "  \"calib_lensmodel\": " << str(r.calib_lensmodel) << ",\n";
  o << "  \"calib_fxycxy\": [" << num(r.calib_fxycxy[0]) << ", " << num(r.calib_fxycxy[1]) << ", "
    << num(r.calib_fxycxy[2]) << ", " << num(r.calib_fxycxy[3]) << "],\n";
  o << "  \"mrcal_fxycxy\": [" << num(r.mrcal_fxycxy[0]) << ", " << num(r.mrcal_fxycxy[1]) << ", "
    << num(r.mrcal_fxycxy[2]) << ", " << num(r.mrcal_fxycxy[3]) << "],\n";
  o << "  \"mrcal_source\": " << str(r.mrcal_source) << ",\n";
  o << "  \"mrcal_command\": " << str(r.mrcal_command) << ",\n";
  o << "  \"mrcal_reported_rms_px\": " << num(r.mrcal_reported_rms_px) << ",\n";
  o << "  \"mrcal_inliers\": " << num(r.mrcal_inliers) << ",\n";
  o << "  \"mrcal_outliers\": " << num(r.mrcal_outliers) << ",\n";
  if (r.mrcal_calobject_warp_m)
    o << "  \"mrcal_calobject_warp_mm\": [" << num(1e3 * (*r.mrcal_calobject_warp_m)[0]) << ", "
      << num(1e3 * (*r.mrcal_calobject_warp_m)[1]) << "],\n";
  else
    o << "  \"mrcal_calobject_warp_mm\": null,\n";
  o << "  \"mrcal_flat_board\": " << (r.mrcal_flat_board ? "true" : "false") << ",\n";
  o << "  \"rms_definition\": \"sqrt(sum |e|^2 / N) over the N corners each fit used, e the 2-D pixel error\",\n";
  o << "  \"image_width\": " << r.image_size.width << ",\n";
  o << "  \"image_height\": " << r.image_size.height << ",\n";
  o << "  \"views\": " << r.views << ",\n";
  o << "  \"corners\": " << r.corners << ",\n";
  o << "  \"grid\": [" << r.imager_diff.grid.nw << ", " << r.imager_diff.grid.nh << "],\n";
  o << "  \"focus_center\": [" << num(r.imager_diff.focus_center.x) << ", " << num(r.imager_diff.focus_center.y)
    << "],\n";
  o << "  \"focus_radius_px\": " << num(r.imager_diff.focus_radius) << ",\n";
  o << "  \"imager_fit_cells\": " << r.imager_diff.fit_cells << ",\n";
  o << "  \"imager_cells\": " << r.imager.cells << ",\n";
  o << "  \"imager_missing_cells\": " << r.imager.missing << ",\n";
  o << "  \"imager_implied_rotation_deg\": " << num(r.imager_diff.rotation_deg()) << ",\n";
  o << "  \"observed_fit_cells\": " << r.observed_diff.fit_cells << ",\n";
  o << "  \"observed_cells\": " << r.observed.cells << ",\n";
  o << "  \"observed_missing_cells\": " << r.observed.missing << ",\n";
  o << "  \"observed_area_fraction\": "
    << num(r.region.area_px2() / (static_cast<double>(r.image_size.width) * r.image_size.height)) << ",\n";
  o << "  \"observed_implied_rotation_deg\": " << num(r.observed_diff.rotation_deg()) << ",\n";
  o << "  \"plots\": [";
  for (size_t i = 0; i < r.plots.size(); ++i) o << (i ? ", " : "") << str(r.plots[i]);
  o << "],\n";
  o << "  \"notes\": [";
  for (size_t i = 0; i < r.notes.size(); ++i) o << (i ? ", " : "") << str(r.notes[i]);
  o << "]\n";
  o << "}\n";
  return o.str();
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
  if (r.mrcal_calobject_warp_m) o << "; mrcal board bow " << fixed(1e3 * cv::norm(*r.mrcal_calobject_warp_m), 2) << " mm";
  return o.str();
}

}  // namespace decal::validate

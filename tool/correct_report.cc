#include "tool/correct_report.h"

#include <cmath>

#include "core/io/json.h"
#include <cstdio>
#include <sstream>

namespace decal::tool {
namespace {

std::string num(double v) { return json_number(v); }

std::string str(const std::string& s) { return json_string(s); }

std::string vec2(const cv::Vec2d& v) { return "[" + num(v[0]) + ", " + num(v[1]) + "]"; }

std::string terms(const TermValues& t) {
  return "{\"cross_ratio\": " + num(t.cross_ratio) + ", \"straight\": " + num(t.straight) +
         ", \"vanishing\": " + num(t.vanishing) + ", \"horizon\": " + num(t.horizon) +
         ", \"focal\": " + num(t.focal) + ", \"total\": " + num(t.total()) + "}";
}

std::string strings(const std::vector<std::string>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + str(v[i]);
  return out + "]";
}

}  // namespace

std::string format_correct_report_json(const CorrectReport& r) {
  std::ostringstream o;
  o << "{\n"
    << "  \"command\": \"correct\",\n"
    << "  \"correction\": " << str(r.correction) << ",\n"
    << "  \"corners\": " << str(r.corners_file) << ",\n"
    << "  \"image_size\": [" << r.image_size.width << ", " << r.image_size.height << "],\n"
    << "  \"views\": " << r.views << ",\n"
    << "  \"corners_present\": " << r.corners_present << ",\n"
    << "  \"cai_deg\": " << (r.correction == "paper" ? num(r.cai_deg) : std::string("null")) << ",\n"
    << "  \"cai_radius_px\": " << num(r.stats.cai_radius_px) << ",\n"
    << "  \"cai_points\": " << r.stats.cai_points << ",\n"
    << "  \"moved_points\": " << r.stats.moved_points << ",\n"
    << "  \"objective_before\": " << terms(r.before) << ",\n"
    << "  \"objective_after\": " << terms(r.after) << ",\n"
    << "  \"iterations\": " << r.stats.iterations << ",\n"
    << "  \"seconds\": " << num(r.seconds) << ",\n"
    << "  \"degenerate_views\": " << strings(r.degenerate_views) << ",\n"
    << "  \"warnings\": " << strings(r.warnings) << ",\n";
  if (r.correction == "paper") {
    o << "  \"focal_px\": " << vec2(r.focal_px) << ",\n"
      << "  \"focal_estimated\": " << (r.focal_estimated ? "true" : "false") << ",\n"
      << "  \"focal_history\": [";
    for (size_t i = 0; i < r.focal_history.size(); ++i) o << (i ? ", " : "") << vec2(r.focal_history[i]);
    o << "],\n"
      << "  \"focal_after\": " << (r.focal_after ? vec2(*r.focal_after) : std::string("null")) << ",\n"
      << "  \"stop_reason\": " << str(r.stop_reason) << "\n";
  } else {
    o << "  \"projective\": {\"model\": " << str(r.projective_model)
      << ", \"objective_before\": " << num(r.stats.objective_before)
      << ", \"objective_after\": " << num(r.stats.objective_after) << ", \"rms_px\": " << num(r.projective_rms_px)
      << "}\n";
  }
  o << "}\n";
  return o.str();
}

}  // namespace decal::tool

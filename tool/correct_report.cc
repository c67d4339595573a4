#include "tool/correct_report.h"

#include <nlohmann/json.hpp>

namespace decal::tool {
namespace {
using Json = nlohmann::ordered_json;

Json vec2(const cv::Vec2d& v) { return {v[0], v[1]}; }

Json terms(const TermValues& t) {
  return {{"cross_ratio", t.cross_ratio}, {"straight", t.straight}, {"vanishing", t.vanishing},
          {"horizon", t.horizon},         {"focal", t.focal},       {"total", t.total()}};
}

}  // namespace

std::string format_correct_report_json(const CorrectReport& r) {
  Json o;
  o["command"] = "correct";
  o["correction"] = r.correction;
  o["corners"] = r.corners_file;
  o["image_size"] = {r.image_size.width, r.image_size.height};
  o["views"] = r.views;
  o["corners_present"] = r.corners_present;
  o["cai_deg"] = r.correction == "paper" ? Json(r.cai_deg) : Json();
  o["cai_radius_px"] = r.stats.cai_radius_px;
  o["cai_points"] = r.stats.cai_points;
  o["moved_points"] = r.stats.moved_points;
  o["objective_before"] = terms(r.before);
  o["objective_after"] = terms(r.after);
  o["iterations"] = r.stats.iterations;
  o["seconds"] = r.seconds;
  o["degenerate_views"] = r.degenerate_views;
  o["warnings"] = r.warnings;
  if (r.correction == "paper") {
    o["focal_px"] = vec2(r.focal_px);
    o["focal_estimated"] = r.focal_estimated;
    Json history = Json::array();
    for (const auto& f : r.focal_history) history.push_back(vec2(f));
    o["focal_history"] = history;
    o["focal_after"] = r.focal_after ? vec2(*r.focal_after) : Json();
    o["stop_reason"] = r.stop_reason;
  } else {
    o["projective"] = {{"model", r.projective_model},
                       {"objective_before", r.stats.objective_before},
                       {"objective_after", r.stats.objective_after},
                       {"rms_px", r.projective_rms_px}};
  }
  return o.dump(2) + "\n";
}

}  // namespace decal::tool

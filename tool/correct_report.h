// The JSON report of "decal correct --report OUT.json" (one object; numbers round-trip exactly,
// a non-finite one is null).
//
//   {"command": "correct", "correction": "paper"|"projective", "corners": FILE,
//    "image_size": [W, H], "views": N, "corners_present": n,
//    "cai_deg": ... (null for projective), "cai_radius_px": ..., "cai_points": ..., "moved_points": ...,
//    "objective_before": TERMS, "objective_after": TERMS,     // core/correction/constraints.h J per term
//    "iterations": ..., "seconds": ..., "warnings": [...],
//    "degenerate_views": [names],                              // excluded from J_FL
//    paper only:      "focal_px": [fx, fy], "focal_estimated": bool, "focal_history": [[fx, fy]...],
//                     "focal_after": [fx, fy] | null, "stop_reason": "..."
//    projective only: "projective": {"model": NAME, "objective_before": ..., "objective_after": ...,
//                     "rms_px": ...}  (its own objective, core/correction/projective.h)
//   }
//   TERMS = {"cross_ratio", "straight", "vanishing", "horizon", "focal", "total"} in px^2.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"
#include "core/correction/constraints.h"

namespace decal::tool {

struct CorrectReport {
  std::string correction, corners_file;
  cv::Size image_size;
  int views = 0, corners_present = 0;
  double cai_deg = 0;
  CorrectionStats stats;
  TermValues before, after;
  std::vector<std::string> warnings, degenerate_views;
  double seconds = 0;
  // paper
  cv::Vec2d focal_px{0, 0};
  bool focal_estimated = false;
  std::vector<cv::Vec2d> focal_history;
  std::optional<cv::Vec2d> focal_after;
  std::string stop_reason;
  // projective
  std::string projective_model;
  double projective_rms_px = 0;
};

std::string format_correct_report_json(const CorrectReport& r);

}  // namespace decal::tool

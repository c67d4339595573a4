// The per-camera record of "decal batch" and its summary.csv / summary.json text.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/camera/figures.h"

namespace decal::tool {

struct CameraSummary {
  std::string name;        // data set directory's base name (OUT/<name>.yaml)
  // ok | gate-failed | bad-input | numerical-failure | crashed | failed | timeout | interrupted
  std::string status;
  std::optional<int> exit_code;  // the camera's decal calibrate exit code (128 + signal if killed); none if never run
  // From OUT/<name>.yaml: camera_matrix's fx fy cx cy, distortion_model, per_view_outliers summed,
  // and the figures the batch summary carries (core/camera/figures.h) by Figure::name().
  std::optional<double> fx, fy, cx, cy;
  std::optional<std::string> model;
  std::optional<int> outliers;
  std::map<std::string, FigureValue> figures;
  double seconds = 0;      // wall time of the camera's run
  std::string error;       // last error line of the run ("" when ok)
};

// Status word of a calibrate exit code (exit codes of the README; >= 128: killed by a signal).
std::string status_of_exit(int exit_code);

// Reads the numbers of CameraSummary from a calibration YAML when it exists and parses.
void read_numbers_from_yaml(const std::string& path, CameraSummary* s);

// The error line of a run's log: the last line starting with "decal" (its own error
// report), else the last non-empty line.
std::string error_line_of_log(const std::string& log);

// CSV with the header name,status,exit_code, the leading figures, fx,fy,cx,cy,seconds,error,
// model,outliers, then the other figures: today
//   name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error,
//   model,outliers,opencv_fit_rms_px,board_warp_kx,board_warp_ky,uncertainty_median_px,imager_coverage,
//   test_rms_all_px,test_outliers,halves_diff_rms_px,halves_diff_max_px,heldout_rms_px
// (RFC 4180 quoting, empty field for an absent value).
std::string format_summary_csv(const std::vector<CameraSummary>& cams);
// {"cameras": [{the CSV's columns in its order, a figure of several values as one array
//   (board_warp: [kx, ky])}, ...], "cameras_total": N, "cameras_failed": K, "jobs": J,
//   "seconds": S}; absent values are null.
std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds);

// "3 cameras: 2 ok, 1 failed (bad-input 1)" — the counts by status, in the order first seen.
std::string status_counts(const std::vector<CameraSummary>& cams);

}  // namespace decal::tool

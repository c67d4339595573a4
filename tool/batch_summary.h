// The per-camera record of "decal batch" and its summary.csv / summary.json text.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace decal::tool {

struct CameraSummary {
  std::string name;        // data set directory's base name (OUT/<name>.yaml)
  // ok | gate-failed | bad-input | numerical-failure | crashed | failed | timeout | interrupted
  std::string status;
  std::optional<int> exit_code;  // the camera's decal calibrate exit code (128 + signal if killed); none if never run
  // From OUT/<name>.yaml (the YAML keys avg_reprojection_error, test_reprojection_error,
  // camera_matrix, distortion_model, per_view_outliers summed, opencv_fit_rms_px, board_warp).
  std::optional<double> rms_px, test_rms_px, fx, fy, cx, cy;
  std::optional<std::string> model;
  std::optional<int> outliers;
  std::optional<double> opencv_fit_rms_px;
  std::optional<cv::Vec2d> board_warp;  // kx, ky in the board's unit (only with --board-warp)
  std::optional<double> uncertainty_median_px, imager_coverage;  // projection_uncertainty_px[1], imager_coverage
  std::optional<double> test_rms_all_px;  // test_reprojection_error_all
  std::optional<int> test_outliers;
  std::optional<double> halves_diff_rms_px, halves_diff_max_px, heldout_rms_px;  // cross_validation (--cross-validate)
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

// CSV with the header
//   name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error,
//   model,outliers,opencv_fit_rms_px,board_warp_kx,board_warp_ky,uncertainty_median_px,imager_coverage,
//   test_rms_all_px,test_outliers,halves_diff_rms_px,halves_diff_max_px,heldout_rms_px
// (RFC 4180 quoting, empty field for an absent value).
std::string format_summary_csv(const std::vector<CameraSummary>& cams);
// {"cameras": [{name, status, exit_code, rms_px, test_rms_px, fx, fy, cx, cy, seconds, error,
//   model, outliers, opencv_fit_rms_px, board_warp: [kx, ky], uncertainty_median_px,
//   imager_coverage, test_rms_all_px, test_outliers, halves_diff_rms_px, halves_diff_max_px,
//   heldout_rms_px}, ...], "cameras_total": N,
//   "cameras_failed": K, "jobs": J, "seconds": S}; absent values are null.
std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds);

// "3 cameras: 2 ok, 1 failed (bad-input 1)" — the counts by status, in the order first seen.
std::string status_counts(const std::vector<CameraSummary>& cams);

}  // namespace decal::tool

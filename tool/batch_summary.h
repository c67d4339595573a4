// The per-camera record of "decal batch" and its summary.csv / summary.json text.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace decal::tool {

struct CameraSummary {
  std::string name;        // data set directory's base name (OUT/<name>.yaml)
  std::string status;      // ok | gate-failed | bad-input | numerical-failure | crashed | failed
  int exit_code = 0;       // the camera's decal calibrate exit code (128 + signal if killed)
  std::optional<double> rms_px, test_rms_px, fx, fy, cx, cy;  // from OUT/<name>.yaml
  double seconds = 0;      // wall time of the camera's run
  std::string error;       // last error line of the run ("" when ok)
};

// Status word of a calibrate exit code (DESIGN.md exit codes; >= 128: killed by a signal).
std::string status_of_exit(int exit_code);

// Reads rms, test rms, fx fy cx cy from a calibration YAML (the DESIGN.md keys
// avg_reprojection_error, test_reprojection_error, camera_matrix) when it exists and parses.
void read_numbers_from_yaml(const std::string& path, CameraSummary* s);

// The error line of a run's log: the last line starting with "decal" (its own error
// report), else the last non-empty line.
std::string error_line_of_log(const std::string& log);

// CSV with the header
//   name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error
// (RFC 4180 quoting, empty field for an absent number).
std::string format_summary_csv(const std::vector<CameraSummary>& cams);
// {"cameras": [...], "cameras_total": N, "cameras_failed": K, "jobs": J, "seconds": S};
// absent numbers are null.
std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds);

}  // namespace decal::tool

#include "tool/batch_summary.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include <opencv2/core.hpp>

#include "core/io/json.h"

namespace decal::tool {

namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string opt(const std::optional<double>& v, const char* absent) { return v ? number(*v) : absent; }

}  // namespace

std::string status_of_exit(int exit_code) {
  switch (exit_code) {
    case 0: return "ok";
    case 1: return "gate-failed";
    case 2: return "bad-input";
    case 3: return "numerical-failure";
    default: return exit_code >= 128 ? "crashed" : "failed";
  }
}

void read_numbers_from_yaml(const std::string& path, CameraSummary* s) {
  if (!std::filesystem::exists(path)) return;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return;
    auto real = [&](const char* key) -> std::optional<double> {
      const cv::FileNode n = fs[key];
      if (n.empty() || !n.isReal()) return std::nullopt;
      return static_cast<double>(n);
    };
    s->rms_px = real("avg_reprojection_error");
    s->test_rms_px = real("test_reprojection_error");
    cv::Mat K;
    fs["camera_matrix"] >> K;
    if (K.rows == 3 && K.cols == 3 && K.type() == CV_64F) {
      s->fx = K.at<double>(0, 0);
      s->fy = K.at<double>(1, 1);
      s->cx = K.at<double>(0, 2);
      s->cy = K.at<double>(1, 2);
    }
  } catch (const cv::Exception&) {
    // an unreadable YAML leaves the numbers absent; the status says what happened
  }
}

std::string error_line_of_log(const std::string& log) {
  std::istringstream in(log);
  std::string line, last, last_decal;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    last = line;
    if (line.rfind("decal", 0) == 0 && line.find("warning:") == std::string::npos) last_decal = line;
  }
  return last_decal.empty() ? last : last_decal;
}

std::string format_summary_csv(const std::vector<CameraSummary>& cams) {
  std::string out = "name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error\n";
  for (const auto& c : cams) {
    char secs[32];
    std::snprintf(secs, sizeof(secs), "%.3f", c.seconds);
    out += csv_field(c.name) + "," + c.status + "," + std::to_string(c.exit_code) + "," + opt(c.rms_px, "") + "," +
           opt(c.test_rms_px, "") + "," + opt(c.fx, "") + "," + opt(c.fy, "") + "," + opt(c.cx, "") + "," +
           opt(c.cy, "") + "," + secs + "," + csv_field(c.error) + "\n";
  }
  return out;
}

std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds) {
  int failed = 0;
  std::string out = "{\n  \"cameras\": [";
  for (size_t i = 0; i < cams.size(); ++i) {
    const auto& c = cams[i];
    failed += c.status != "ok";
    char secs[32];
    std::snprintf(secs, sizeof(secs), "%.3f", c.seconds);
    out += std::string(i ? "," : "") + "\n    {\"name\": " + json_string(c.name) + ", \"status\": " +
           json_string(c.status) + ", \"exit_code\": " + std::to_string(c.exit_code) +
           ", \"rms_px\": " + opt(c.rms_px, "null") + ", \"test_rms_px\": " + opt(c.test_rms_px, "null") +
           ", \"fx\": " + opt(c.fx, "null") + ", \"fy\": " + opt(c.fy, "null") + ", \"cx\": " + opt(c.cx, "null") +
           ", \"cy\": " + opt(c.cy, "null") + ", \"seconds\": " + secs + ", \"error\": " + json_string(c.error) + "}";
  }
  char secs[32];
  std::snprintf(secs, sizeof(secs), "%.3f", seconds);
  out += std::string(cams.empty() ? "" : "\n  ") + "],\n  \"cameras_total\": " + std::to_string(cams.size()) +
         ",\n  \"cameras_failed\": " + std::to_string(failed) + ",\n  \"jobs\": " + std::to_string(jobs) +
         ",\n  \"seconds\": " + secs + "\n}\n";
  return out;
}

}  // namespace decal::tool

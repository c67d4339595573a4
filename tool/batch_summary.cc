#include "tool/batch_summary.h"
#include "core/io/read_file.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace decal::tool {

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

// The summary's numbers carry 10 significant digits and the seconds 3 decimals, in the CSV
// and the JSON alike.
std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", s);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv(const std::optional<double>& v) { return v ? number(*v) : ""; }
std::string csv(const std::optional<int>& v) { return v ? std::to_string(*v) : ""; }
std::string csv(const std::optional<std::string>& v) { return v ? csv_field(*v) : ""; }

// A JSON number that prints as the CSV's text (nlohmann writes the shortest text that reads
// back the same double, which for a %.10g value is that text); non-finite -> null.
Json json_number_of(const std::string& text) { return std::strtod(text.c_str(), nullptr); }
Json json_of(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json_number_of(number(*v)) : Json(nullptr);
}
Json json_of(const std::optional<int>& v) { return v ? Json(*v) : Json(nullptr); }
Json json_of(const std::optional<std::string>& v) { return v ? Json(*v) : Json(nullptr); }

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
  const auto text = read_whole_file(path);
  if (!text) return;
  try {
    // Parsed from memory: cv::FileStorage reads what follows a '?' in a file name as options.
    cv::FileStorage fs(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return;
    auto real = [&](const char* key) -> std::optional<double> {
      const cv::FileNode n = fs[key];
      if (n.empty() || !n.isReal()) return std::nullopt;
      return static_cast<double>(n);
    };
    s->rms_px = real("avg_reprojection_error");
    s->test_rms_px = real("test_reprojection_error");
    s->opencv_fit_rms_px = real("opencv_fit_rms_px");
    cv::Mat K;
    fs["camera_matrix"] >> K;
    if (K.rows == 3 && K.cols == 3 && K.type() == CV_64F) {
      s->fx = K.at<double>(0, 0);
      s->fy = K.at<double>(1, 1);
      s->cx = K.at<double>(0, 2);
      s->cy = K.at<double>(1, 2);
    }
    if (fs["distortion_model"].isString()) s->model = static_cast<std::string>(fs["distortion_model"]);
    // per_view_outliers is written only when some corner was rejected.
    cv::Mat outliers;
    fs["per_view_outliers"] >> outliers;
    s->outliers = outliers.empty() ? 0 : static_cast<int>(std::lround(cv::sum(outliers)[0]));
    cv::Mat warp;
    fs["board_warp"] >> warp;
    if (warp.total() == 2 && warp.depth() == CV_64F) s->board_warp = cv::Vec2d(warp.at<double>(0), warp.at<double>(1));
    cv::Mat uncertainty;
    fs["projection_uncertainty_px"] >> uncertainty;
    if (uncertainty.total() == 3 && uncertainty.depth() == CV_64F) s->uncertainty_median_px = uncertainty.at<double>(1);
    s->imager_coverage = real("imager_coverage");
    s->test_rms_all_px = real("test_reprojection_error_all");
    if (fs["test_outliers"].isInt()) s->test_outliers = static_cast<int>(fs["test_outliers"]);
    if (const cv::FileNode x = fs["cross_validation"]; x.isMap()) {
      auto field = [&](const char* key) -> std::optional<double> {
        return x[key].isReal() ? std::optional<double>(static_cast<double>(x[key])) : std::nullopt;
      };
      s->halves_diff_rms_px = field("halves_diff_rms_px");
      s->halves_diff_max_px = field("halves_diff_max_px");
      s->heldout_rms_px = field("heldout_rms_px");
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
  std::string out =
      "name,status,exit_code,rms_px,test_rms_px,fx,fy,cx,cy,seconds,error,"
      "model,outliers,opencv_fit_rms_px,board_warp_kx,board_warp_ky,uncertainty_median_px,imager_coverage,"
      "test_rms_all_px,test_outliers,halves_diff_rms_px,halves_diff_max_px,heldout_rms_px\n";
  for (const auto& c : cams) {
    const std::optional<double> kx = c.board_warp ? std::optional<double>((*c.board_warp)[0]) : std::nullopt;
    const std::optional<double> ky = c.board_warp ? std::optional<double>((*c.board_warp)[1]) : std::nullopt;
    out += csv_field(c.name) + "," + c.status + "," + csv(c.exit_code) + "," + csv(c.rms_px) + "," +
           csv(c.test_rms_px) + "," + csv(c.fx) + "," + csv(c.fy) + "," + csv(c.cx) + "," + csv(c.cy) + "," +
           seconds_text(c.seconds) + "," + csv_field(c.error) + "," + csv(c.model) + "," + csv(c.outliers) + "," +
           csv(c.opencv_fit_rms_px) + "," + csv(kx) + "," + csv(ky) + "," + csv(c.uncertainty_median_px) + "," +
           csv(c.imager_coverage) + "," + csv(c.test_rms_all_px) + "," + csv(c.test_outliers) + "," +
           csv(c.halves_diff_rms_px) + "," + csv(c.halves_diff_max_px) + "," + csv(c.heldout_rms_px) + "\n";
  }
  return out;
}

std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds) {
  int failed = 0;
  Json list = Json::array();
  for (const auto& c : cams) {
    failed += c.status != "ok";
    Json j;
    j["name"] = c.name;
    j["status"] = c.status;
    j["exit_code"] = json_of(c.exit_code);
    j["rms_px"] = json_of(c.rms_px);
    j["test_rms_px"] = json_of(c.test_rms_px);
    j["fx"] = json_of(c.fx);
    j["fy"] = json_of(c.fy);
    j["cx"] = json_of(c.cx);
    j["cy"] = json_of(c.cy);
    j["seconds"] = json_number_of(seconds_text(c.seconds));
    j["error"] = c.error;
    j["model"] = json_of(c.model);
    j["outliers"] = json_of(c.outliers);
    j["opencv_fit_rms_px"] = json_of(c.opencv_fit_rms_px);
    j["board_warp"] = c.board_warp ? Json::array({json_of(std::optional<double>((*c.board_warp)[0])),
                                                  json_of(std::optional<double>((*c.board_warp)[1]))})
                                   : Json(nullptr);
    j["uncertainty_median_px"] = json_of(c.uncertainty_median_px);
    j["imager_coverage"] = json_of(c.imager_coverage);
    j["test_rms_all_px"] = json_of(c.test_rms_all_px);
    j["test_outliers"] = json_of(c.test_outliers);
    j["halves_diff_rms_px"] = json_of(c.halves_diff_rms_px);
    j["halves_diff_max_px"] = json_of(c.halves_diff_max_px);
    j["heldout_rms_px"] = json_of(c.heldout_rms_px);
    list.push_back(std::move(j));
  }
  Json out;
  out["cameras"] = std::move(list);
  out["cameras_total"] = cams.size();
  out["cameras_failed"] = failed;
  out["jobs"] = jobs;
  out["seconds"] = json_number_of(seconds_text(seconds));
  // Names are file names, any bytes: invalid UTF-8 becomes U+FFFD instead of an exception.
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string status_counts(const std::vector<CameraSummary>& cams) {
  std::vector<std::string> order;
  std::map<std::string, int> count;
  for (const auto& c : cams)
    if (count[c.status]++ == 0) order.push_back(c.status);
  const int ok = count.count("ok") ? count["ok"] : 0;
  std::string out = std::to_string(cams.size()) + (cams.size() == 1 ? " camera: " : " cameras: ") +
                    std::to_string(ok) + " ok, " + std::to_string(static_cast<int>(cams.size()) - ok) + " failed";
  std::string detail;
  for (const auto& s : order)
    if (s != "ok") detail += (detail.empty() ? "" : ", ") + s + " " + std::to_string(count[s]);
  return detail.empty() ? out : out + " (" + detail + ")";
}

}  // namespace decal::tool

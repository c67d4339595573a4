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

// ---- figures (core/camera/figures.h) --------------------------------------------------

// The batch rows of the table, leading or not, in table order.
std::vector<const Figure*> batch_figures(bool leading) {
  std::vector<const Figure*> out;
  for (const Figure& f : figure_table())
    if (f.carried_by(kBatchSummary) && f.batch_leading == leading) out.push_back(&f);
  return out;
}

// The values of `f` the summary shows: every value, or the one of batch_part.
std::vector<std::optional<double>> shown_values(const CameraSummary& c, const Figure& f) {
  const int n = f.batch_part < 0 ? f.size : 1;
  const auto it = c.figures.find(f.name());
  std::vector<std::optional<double>> out(n);
  if (it != c.figures.end())
    for (int i = 0; i < n; ++i) out[i] = it->second[f.batch_part < 0 ? i : f.batch_part];
  return out;
}

std::string csv_header(const std::vector<const Figure*>& figures) {
  std::string out;
  for (const Figure* f : figures) {
    if (f->batch_part < 0 && f->size > 1)
      for (const std::string& part : f->part_names()) out += std::string(",") + f->batch_name + "_" + part;
    else
      out += std::string(",") + f->batch_name;
  }
  return out;
}

std::string csv_fields(const CameraSummary& c, const std::vector<const Figure*>& figures) {
  std::string out;
  for (const Figure* f : figures)
    for (const std::optional<double>& v : shown_values(c, *f))
      out += "," + (f->kind == FigureKind::count ? csv(v ? std::optional<int>(static_cast<int>(*v)) : std::nullopt) : csv(v));
  return out;
}

void put_json_fields(Json& j, const CameraSummary& c, const std::vector<const Figure*>& figures) {
  for (const Figure* f : figures) {
    const std::vector<std::optional<double>> values = shown_values(c, *f);
    const auto json_value = [&](const std::optional<double>& v) {
      return f->kind == FigureKind::count ? json_of(v ? std::optional<int>(static_cast<int>(*v)) : std::nullopt)
                                          : json_of(v);
    };
    if (values.size() == 1) {
      j[f->batch_name] = json_value(values[0]);
    } else if (!values[0]) {
      j[f->batch_name] = nullptr;
    } else {
      Json a = Json::array();
      for (const auto& v : values) a.push_back(json_value(v));
      j[f->batch_name] = a;
    }
  }
}

// A figure as the YAML holds it, nullopt when absent or not of the figure's type.
std::optional<FigureValue> figure_from_yaml(const cv::FileStorage& fs, const Figure& f) {
  cv::FileNode n;
  if (f.group) {
    const cv::FileNode g = fs[f.group];
    if (!g.isMap()) return std::nullopt;
    n = g[f.key];
  } else {
    n = fs[f.key];
  }
  switch (f.kind) {
    case FigureKind::real:
      if (n.isReal()) return FigureValue{static_cast<double>(n)};
      break;
    case FigureKind::count:
      if (n.isInt()) return FigureValue{static_cast<double>(static_cast<int>(n))};
      break;
    case FigureKind::vector: {
      cv::Mat m;
      n >> m;
      if (static_cast<int>(m.total()) == f.size && m.depth() == CV_64F) return FigureValue(m.begin<double>(), m.end<double>());
      break;
    }
  }
  return std::nullopt;
}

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
    for (const Figure& f : figure_table())
      if (f.carried_by(kBatchSummary))
        if (const auto v = figure_from_yaml(fs, f)) s->figures[f.name()] = *v;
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
  const std::vector<const Figure*> leading = batch_figures(true), rest = batch_figures(false);
  std::string out = "name,status,exit_code" + csv_header(leading) + ",fx,fy,cx,cy,seconds,error,model,outliers" +
                    csv_header(rest) + "\n";
  for (const auto& c : cams)
    out += csv_field(c.name) + "," + c.status + "," + csv(c.exit_code) + csv_fields(c, leading) + "," + csv(c.fx) +
           "," + csv(c.fy) + "," + csv(c.cx) + "," + csv(c.cy) + "," + seconds_text(c.seconds) + "," +
           csv_field(c.error) + "," + csv(c.model) + "," + csv(c.outliers) + csv_fields(c, rest) + "\n";
  return out;
}

std::string format_summary_json(const std::vector<CameraSummary>& cams, int jobs, double seconds) {
  const std::vector<const Figure*> leading = batch_figures(true), rest = batch_figures(false);
  int failed = 0;
  Json list = Json::array();
  for (const auto& c : cams) {
    failed += c.status != "ok";
    Json j;
    j["name"] = c.name;
    j["status"] = c.status;
    j["exit_code"] = json_of(c.exit_code);
    put_json_fields(j, c, leading);
    j["fx"] = json_of(c.fx);
    j["fy"] = json_of(c.fy);
    j["cx"] = json_of(c.cx);
    j["cy"] = json_of(c.cy);
    j["seconds"] = json_number_of(seconds_text(c.seconds));
    j["error"] = c.error;
    j["model"] = json_of(c.model);
    j["outliers"] = json_of(c.outliers);
    put_json_fields(j, c, rest);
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

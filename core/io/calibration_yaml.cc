// Calibration <-> YAML (docs/formats.md, "Calibration YAML") through cv::FileStorage.
//
// Writer: the keys of OpenCV's calibration sample first (so its loaders work unchanged;
// both frame-count keys nr_of_frames and nframes), then decal's own keys. Scalars that are
// lengths or errors are written as double (%.16e, exact round trip); counts as int.
// The figures (avg_reprojection_error, opencv_fit_*, test_*, cross_validation, board_warp,
// projection_uncertainty_px, imager_coverage, ...) are the YAML rows of core/camera/figures.h,
// each section at its place below; an optional one is written when computed. Other keys written
// only when they apply: distortion_params/_center/_domain (a model is set; _center when the
// model has one), per_view_outliers (non-empty), fisheye_camera_matrix /
// fisheye_distortion_coefficients / fisheye_fit_rms_px / fisheye_fit_max_px
// (core/calibrate/fisheye_fit.h), correction (the decoupled method), model_selection (--model
// auto). No wall-clock key other than calibration_time, so two writes of the same Calibration
// differ in that line only.
//
// Reader: a file with decal_version is decal's own and must have every key the writer
// always writes. A file without it (plain OpenCV calibration output) needs only
// image_width, image_height and camera_matrix; its distortion_coefficients (4, 5, 8, or
// 12/14 with zeros past the 8th) become the model of OpenCV's coefficients when that model is
// registered, else the calibration has no native distortion model.
#include "core/io/calibration_yaml.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <sstream>
#include <optional>

#include "core/io/read_file.h"
#include "core/io/atomic_file.h"
#include "core/io/nesting_depth.h"
#include "core/io/xml_shape.h"
#include "core/io/yaml_shape.h"
#include "core/board.h"
#include "core/camera/figures.h"
#include "core/camera/registry.h"
#include "core/error.h"

namespace decal {

namespace {

cv::Mat row_matrix(const std::vector<double>& v) {
  return cv::Mat(1, static_cast<int>(v.size()), CV_64F, const_cast<double*>(v.data())).clone();
}

// Row-major elements of a CV_64F matrix (MatIterator divides by zero on an empty one).
std::vector<double> elements(const cv::Mat& m) {
  std::vector<double> v;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) v.push_back(m.at<double>(r, c));
  return v;
}

// ---- reading helpers: every problem names the file and the key -------------------------

class YamlReader {
 public:
  YamlReader(const std::string& path, const cv::FileStorage& fs) : path_(path), fs_(fs) {
    decal_file_ = !fs_["decal_version"].isNone();
  }
  bool decal_file() const { return decal_file_; }
  bool has(const char* key) const { return !fs_[key].isNone(); }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(path_, 0, "key " + key + ": " + what);
  }
  [[noreturn]] void missing(const std::string& key) const { throw InputError(path_, 0, "missing key " + key); }

  // `required`: always required; `decal_required`: required in decal's own files.
  std::optional<double> real(const char* key, bool required) const {
    const cv::FileNode n = fs_[key];
    if (n.isNone()) {
      if (required) missing(key);
      return std::nullopt;
    }
    if (!n.isReal() && !n.isInt()) fail(key, "is not a number");
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(key, "is not finite");
    return v;
  }
  std::optional<int> integer(const char* key, bool required) const {
    const auto v = real(key, required);
    if (!v) return std::nullopt;
    if (*v != std::floor(*v) || std::fabs(*v) > 1e9) fail(key, "is not an integer");
    return static_cast<int>(*v);
  }
  std::optional<std::string> text(const char* key, bool required) const {
    const cv::FileNode n = fs_[key];
    if (n.isNone()) {
      if (required) missing(key);
      return std::nullopt;
    }
    if (!n.isString()) fail(key, "is not a string");
    return static_cast<std::string>(n);
  }
  // A matrix converted to double; rows/cols < 0 mean any.
  std::optional<cv::Mat> matrix(const char* key, bool required, int rows, int cols) const {
    const cv::FileNode n = fs_[key];
    if (n.isNone()) {
      if (required) missing(key);
      return std::nullopt;
    }
    if (!n.isMap() || !n["rows"].isInt() || !n["cols"].isInt() || !n["dt"].isString() || n["data"].isNone())
      fail(key, "is not an !!opencv-matrix");
    // before cv::read, which allocates rows x cols first: a size its data cannot fill is refused
    const int declared_rows = n["rows"], declared_cols = n["cols"];
    const long long numbers = n["data"].isSeq() ? static_cast<long long>(n["data"].size()) : 1;
    if (declared_rows < 0 || declared_cols < 0 || static_cast<long long>(declared_rows) * declared_cols > numbers)
      fail(key, "declares " + std::to_string(declared_rows) + "x" + std::to_string(declared_cols) + " but holds " +
                    std::to_string(numbers) + " numbers");
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      fail(key, "is not a readable !!opencv-matrix");
    }
    if ((rows >= 0 && m.rows != rows) || (cols >= 0 && m.cols != cols))
      fail(key, "is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected " +
                    (rows >= 0 ? std::to_string(rows) : std::string("N")) + "x" +
                    (cols >= 0 ? std::to_string(cols) : std::string("N")));
    if (m.channels() != 1) fail(key, "has more than one channel");
    cv::Mat d;
    if (!m.empty()) m.convertTo(d, CV_64F);
    else d = cv::Mat(m.rows, m.cols, CV_64F);
    for (int r = 0; r < d.rows; ++r)
      for (int c = 0; c < d.cols; ++c)
        if (!std::isfinite(d.at<double>(r, c))) fail(key, "has a non-finite element");
    return d;
  }
  std::optional<std::vector<std::string>> strings(const char* key, bool required) const {
    const cv::FileNode n = fs_[key];
    if (n.isNone()) {
      if (required) missing(key);
      return std::nullopt;
    }
    if (!n.isSeq()) fail(key, "is not a sequence");
    std::vector<std::string> out;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!(*it).isString()) fail(key, "has an element that is not a string");
      out.push_back(static_cast<std::string>(*it));
    }
    return out;
  }
  cv::FileNode node(const char* key) const { return fs_[key]; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const cv::FileStorage& fs_;
  bool decal_file_ = false;
};

std::vector<double> opencv8_from(const YamlReader& y, const cv::Mat& d) {
  const std::vector<double> v = elements(d);
  if (d.rows != 1 && d.cols != 1) y.fail("distortion_coefficients", "is not a vector");
  const size_t n = v.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    y.fail("distortion_coefficients", "has " + std::to_string(n) + " elements, expected 4, 5, 8, 12 or 14");
  for (size_t i = 8; i < n; ++i)
    if (v[i] != 0.0)
      y.fail("distortion_coefficients", "coefficient " + std::to_string(i + 1) +
                                            " is not zero (thin-prism/tilt terms are not supported)");
  std::vector<double> out(8, 0.0);
  for (size_t i = 0; i < n && i < 8; ++i) out[i] = v[i];
  return out;
}

// ---- figures (core/camera/figures.h) -------------------------------------------------

std::optional<FigureValue> read_figure(const YamlReader& y, const Figure& f, bool required) {
  switch (f.kind) {
    case FigureKind::real:
      if (const auto v = y.real(f.key, required)) return FigureValue{*v};
      break;
    case FigureKind::count:
      if (const auto n = y.integer(f.key, required)) {
        if (*n < 0) y.fail(f.key, "is negative");
        return FigureValue{static_cast<double>(*n)};
      }
      break;
    case FigureKind::vector:
      if (const auto m = y.matrix(f.key, required, 1, f.size)) return elements(*m);
      break;
  }
  return std::nullopt;
}

// Every figure the YAML carries, in table order; decal's own files must have the ones every
// calibration has. A group is a map that holds all of its figures.
void read_figures(const YamlReader& y, Calibration& cal) {
  std::vector<std::string> groups_read;
  for (const Figure& f : figure_table()) {
    if (!f.carried_by(kYaml)) continue;
    if (!f.group) {
      if (const auto v = read_figure(y, f, y.decal_file() && f.always)) f.set(cal, *v);
      continue;
    }
    if (std::find(groups_read.begin(), groups_read.end(), f.group) != groups_read.end()) continue;
    groups_read.push_back(f.group);
    const cv::FileNode g = y.node(f.group);
    if (g.isNone()) continue;
    if (!g.isMap()) y.fail(f.group, "is not a map");
    for (const Figure& member : figure_table()) {
      if (!member.group || std::string(member.group) != f.group || !member.carried_by(kYaml)) continue;
      const cv::FileNode n = g[member.key];
      if (n.isNone()) y.missing(member.name());
      if (!n.isReal() && !n.isInt()) y.fail(member.name(), "is not a number");
      member.set(cal, {static_cast<double>(n)});
    }
    if (const cv::FileNode t = g["failure"]; !t.isNone()) {
      if (!t.isString()) y.fail((std::string(f.group) + ".failure").c_str(), "is not a string");
      set_group_failure(cal, f.group, static_cast<std::string>(t));
    }
  }
}

}  // namespace

void write_figures_yaml(cv::FileStorage& fs, const CalibrationFigures& figures, FigureSection section) {
  for (const FigureRun& run : figure_runs(section, kYaml)) {
    const Figure& first = *run.rows.front();
    if (!first.get(figures)) continue;
    if (first.yaml_comment) fs.writeComment(first.yaml_comment);
    if (run.group) fs << run.group << "{";
    for (const Figure* f : run.rows) {
      const FigureValue v = f->get(figures).value();  // a group's figures are there together
      switch (f->kind) {
        case FigureKind::real: fs << f->key << v[0]; break;
        case FigureKind::count: fs << f->key << static_cast<int>(v[0]); break;
        case FigureKind::vector: fs << f->key << row_matrix(v); break;
      }
    }
    if (run.group) {
      if (const std::string why = group_failure(figures, run.group); !why.empty()) cv::write(fs, "failure", why);
      fs << "}";
    }
  }
}

std::string format_calibration_yaml(const Calibration& cal) {
  const size_t n = cal.poses.size();
  if (cal.per_view_rms.size() != n || (!cal.image_names.empty() && cal.image_names.size() != n) ||
      (!cal.per_view_outliers.empty() && cal.per_view_outliers.size() != n))
    throw InputError("calibration YAML: per-view lists differ in length (poses " + std::to_string(n) +
                     ", per_view_rms " + std::to_string(cal.per_view_rms.size()) + ", image_names " +
                     std::to_string(cal.image_names.size()) + ")");
  if (cal.opencv8.size() != 8)
    throw InputError("calibration YAML: opencv8 has " + std::to_string(cal.opencv8.size()) + " coefficients, not 8");
  // FileStorage's emitter writes a text that starts and ends with the same quote as it is
  // (it takes it for quoted already): the reader would drop those quotes.
  for (const auto& name : cal.image_names)
    if (name.size() >= 2 && (name[0] == '\'' || name[0] == '"') && name.back() == name[0])
      throw InputError("calibration YAML: image name " + quote_input(name) +
                       " starts and ends with a quote and cannot be stored");

  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  // --- keys of OpenCV's calibration sample
  cv::write(fs, "calibration_time", cal.calibration_time.empty() ? local_time_text() : cal.calibration_time);
  fs << "nr_of_frames" << static_cast<int>(n);
  fs << "nframes" << static_cast<int>(n);
  fs << "image_width" << cal.camera.image_width;
  fs << "image_height" << cal.camera.image_height;
  fs << "board_width" << cal.board_width;
  fs << "board_height" << cal.board_height;
  fs << "square_size" << cal.square_size;
  fs << "camera_matrix" << cv::Mat(cal.camera.K);
  fs.writeComment("OpenCV k1 k2 p1 p2 k3 k4 k5 k6, fitted to the native distortion model");
  fs << "distortion_coefficients" << row_matrix(cal.opencv8);
  write_figures_yaml(fs, cal, FigureSection::reprojection);
  cv::Mat per_view(static_cast<int>(n), 1, CV_64F), extrinsics(static_cast<int>(n), 6, CV_64F);
  for (size_t i = 0; i < n; ++i) {
    per_view.at<double>(static_cast<int>(i)) = cal.per_view_rms[i];
    for (int k = 0; k < 3; ++k) {
      extrinsics.at<double>(static_cast<int>(i), k) = cal.poses[i].rvec[k];
      extrinsics.at<double>(static_cast<int>(i), 3 + k) = cal.poses[i].tvec[k];
    }
  }
  fs << "per_view_reprojection_errors" << per_view;
  fs.writeComment("rvec, tvec per view: board -> camera (OpenCV convention)");
  fs << "extrinsic_parameters" << extrinsics;

  // --- decal's own keys
  cv::write(fs, "decal_version", std::string(DECAL_VERSION));
  cv::write(fs, "method", cal.method);
  cv::write(fs, "length_unit", cal.length_unit);
  if (cal.camera.distortion) {
    const DistortionModel& m = *cal.camera.distortion;
    cv::write(fs, "distortion_model", m.name());
    std::string names;
    for (const auto& p : m.param_names()) names += " " + p;
    fs.writeComment("distortion_params:" + names);
    fs << "distortion_params" << row_matrix(m.params());
    if (m.has_centre()) fs << "distortion_center" << row_matrix({m.centre().x, m.centre().y});
    cv::write(fs, "distortion_domain", to_string(m.domain()));
  } else {
    cv::write(fs, "distortion_model", std::string("none"));
  }
  // the native model's own K and D when no fit was made (a calibration not from calibrate())
  std::optional<Calibration::FisheyeFit> f = cal.fisheye_fit;
  if (const auto same = cal.camera.distortion ? cal.camera.distortion->fisheye_equivalent() : std::nullopt; same && !f)
    f = Calibration::FisheyeFit{cal.camera.K, *same, 0.0, 0.0, true};
  if (f) {
    if (f->exact)
      fs.writeComment("cv::fisheye K and D (k1 k2 k3 k4), exactly the native model (cv::fisheye::projectPoints "
                      "takes alpha = K(0,1)/K(0,0); its undistortion functions ignore K(0,1))");
    else
      fs.writeComment("cv::fisheye K and D (k1 k2 k3 k4) fitted to the native model over the observed region "
                      "(rays below 90 degrees); fit RMS and max in px");
    fs << "fisheye_camera_matrix" << cv::Mat(f->K);
    fs << "fisheye_distortion_coefficients" << row_matrix(f->D);
    fs << "fisheye_fit_rms_px" << f->rms_px;
    fs << "fisheye_fit_max_px" << f->max_px;
  }
  write_figures_yaml(fs, cal, FigureSection::opencv_fit);
  write_figures_yaml(fs, cal, FigureSection::held_out);
  write_figures_yaml(fs, cal, FigureSection::board);
  if (const auto& sel = cal.model_selection) {  // --model auto: what was chosen over what
    fs << "model_selection" << "{";
    cv::write(fs, "criterion", sel->criterion);
    cv::write(fs, "chosen", sel->chosen);
    fs << "chosen_score" << sel->chosen_score;
    if (!sel->runner_up.empty()) {
      cv::write(fs, "runner_up", sel->runner_up);
      fs << "runner_up_score" << sel->runner_up_score;
      fs << "runner_up_score_is_bound" << static_cast<int>(sel->runner_up_score_is_bound);
    }
    fs << "board_warp_estimated" << static_cast<int>(sel->board_warp_estimated);
    cv::write(fs, "board_warp_rule", sel->board_warp_rule);
    if (sel->flat_score) fs << "flat_score" << *sel->flat_score;
    if (sel->bowed_score) fs << "bowed_score" << *sel->bowed_score;
    if (!sel->skipped.empty()) {
      fs << "skipped" << "[";
      for (const auto& s : sel->skipped) cv::write(fs, cv::String(), s);
      fs << "]";
    }
    if (!sel->for_consumers.empty()) {  // --for: chosen among the models those consumers load exactly
      cv::write(fs, "for", sel->for_consumers);
      cv::write(fs, "unrestricted_choice", sel->unrestricted);
      fs << "unrestricted_score" << sel->unrestricted_score;
      fs << "held_out_given_up_px" << sel->chosen_score - sel->unrestricted_score;
    }
    fs << "}";
  }
  write_figures_yaml(fs, cal, FigureSection::uncertainty);
  write_figures_yaml(fs, cal, FigureSection::coverage);
  fs << "image_names" << "[";
  // Every text through cv::write, not fs << text: operator<< takes a text starting with '[' or
  // '{' for the start of a structure. cv::write quotes every text YAML would read otherwise.
  for (const auto& name : cal.image_names) cv::write(fs, cv::String(), name);
  fs << "]";
  if (!cal.per_view_outliers.empty()) {
    cv::Mat out(static_cast<int>(n), 1, CV_32S);
    for (size_t i = 0; i < n; ++i) out.at<int>(static_cast<int>(i)) = cal.per_view_outliers[i];
    fs << "per_view_outliers" << out;
  }
  if (cal.correction) {
    const CorrectionStats& c = *cal.correction;
    fs << "correction" << "{";
    cv::write(fs, "kind", c.kind);
    fs << "cai_radius_px" << c.cai_radius_px;
    fs << "cai_points" << c.cai_points;
    fs << "moved_points" << c.moved_points;
    fs << "objective_before" << c.objective_before;
    fs << "objective_after" << c.objective_after;
    fs << "iterations" << c.iterations;
    fs << "}";
  }
  return fs.releaseAndGetString();
}

void write_calibration_yaml(const std::string& path, const Calibration& cal) {
  write_file_atomic(path, format_calibration_yaml(cal));
}

Calibration read_calibration_yaml(const std::string& path) {
  // Read the text ourselves: FileStorage logs its own message on stderr for a missing file,
  // and the CLI promises a single line.
  return parse_calibration_yaml(read_whole_file_or_throw(path, "cannot open calibration file"), path);
}

namespace {

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

Calibration read_keys(const cv::FileStorage& fs, const std::string& path);

}  // namespace

void open_yaml_text(cv::FileStorage& fs, const std::string& text, const std::string& path, const std::string& kind) {
  if (text.empty()) throw InputError(path, 0, "empty " + kind);
  // before cv::FileStorage: its XML parser crashes on NUL bytes, its parser recurses once per level
  if (text.find('\0') != std::string::npos) throw InputError(path, 0, "contains a NUL byte: not a text file");
  refuse_deep_nesting(text, path);
  refuse_misindented_yaml(text, path);
  refuse_truncated_xml(text, path);
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
      throw InputError(path, 0, "not a readable YAML/XML " + kind);
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "not a readable YAML/XML " + kind + " (" + one_line(e.err) + ")");
  } catch (const std::exception& e) {  // OpenCV's parser also fails with std::length_error
    throw InputError(path, 0, "not a readable YAML/XML " + kind + " (" + one_line(e.what()) + ")");
  }
}

Calibration parse_calibration_yaml(const std::string& text, const std::string& path) {
  cv::FileStorage fs;
  open_yaml_text(fs, text, path, "calibration file");
  // Keys are looked up in the root node, which FileNode asserts is a map.
  if (!fs.root().isMap()) throw InputError(path, 0, "not a YAML/XML map of keys");
  try {
    return read_keys(fs, path);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "malformed calibration file (" + one_line(e.err) + ")");
  }
}

namespace {

Calibration read_keys(const cv::FileStorage& fs, const std::string& path) {
  const YamlReader y(path, fs);
  const bool decal = y.decal_file();
  Calibration cal;

  cal.camera.image_width = *y.integer("image_width", true);
  cal.camera.image_height = *y.integer("image_height", true);
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0) y.fail("image_width", "image size must be positive");
  cal.board_width = y.integer("board_width", decal).value_or(0);
  cal.board_height = y.integer("board_height", decal).value_or(0);
  cal.square_size = y.real("square_size", decal).value_or(0.0);
  cal.calibration_time = y.text("calibration_time", decal).value_or("");

  const cv::Mat K = *y.matrix("camera_matrix", true, 3, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cal.camera.K(r, c) = K.at<double>(r, c);
  if (!(cal.camera.K(0, 0) > 0) || !(cal.camera.K(1, 1) > 0) || cal.camera.K(1, 0) != 0 || cal.camera.K(2, 0) != 0 || cal.camera.K(2, 1) != 0 ||
      cal.camera.K(2, 2) != 1)
    y.fail("camera_matrix", "is not [fx skew cx; 0 fy cy; 0 0 1] with fx, fy > 0");

  if (auto d = y.matrix("distortion_coefficients", decal, -1, -1)) cal.opencv8 = opencv8_from(y, *d);

  // Frame count: either key; both must agree when both are there.
  const auto nr = y.integer("nr_of_frames", false), nf = y.integer("nframes", false);
  if (decal && !nr) y.missing("nr_of_frames");
  if (nr && nf && *nr != *nf) y.fail("nframes", "differs from nr_of_frames");
  const std::optional<int> frames = nr ? nr : nf;
  if (frames && *frames < 0) y.fail("nr_of_frames", "is negative");

  const bool need_views = decal && frames.value_or(0) > 0;
  const int rows = frames.value_or(-1);
  if (auto e = y.matrix("per_view_reprojection_errors", need_views, rows, 1))
    cal.per_view_rms = elements(*e);
  if (auto x = y.matrix("extrinsic_parameters", need_views, rows, 6)) {
    for (int i = 0; i < x->rows; ++i) {
      Pose p;
      for (int k = 0; k < 3; ++k) {
        p.rvec[k] = x->at<double>(i, k);
        p.tvec[k] = x->at<double>(i, 3 + k);
      }
      cal.poses.push_back(p);
    }
  }
  if (!cal.per_view_rms.empty() && !cal.poses.empty() && cal.per_view_rms.size() != cal.poses.size())
    y.fail("extrinsic_parameters", "has " + std::to_string(cal.poses.size()) + " rows, per_view_reprojection_errors " +
                                       std::to_string(cal.per_view_rms.size()));

  cal.method = y.text("method", decal).value_or("");
  cal.length_unit = y.text("length_unit", decal).value_or(decal ? "" : "mm");
  if (decal || y.has("length_unit")) {  // what is read must be writable and read back
    try {
      metres_per_unit(cal.length_unit);
    } catch (const InputError& e) {
      y.fail("length_unit", e.what());
    }
  }
  read_figures(y, cal);
  if (auto fk = y.matrix("fisheye_camera_matrix", false, 3, 3)) {
    Calibration::FisheyeFit f;
    for (int i = 0; i < 9; ++i) f.K.val[i] = fk->at<double>(i);
    if (auto fd = y.matrix("fisheye_distortion_coefficients", true, 1, 4))
      for (int i = 0; i < 4; ++i) f.D[i] = fd->at<double>(i);
    f.rms_px = y.real("fisheye_fit_rms_px", false).value_or(0.0);
    f.max_px = y.real("fisheye_fit_max_px", false).value_or(0.0);
    cal.fisheye_fit = f;
  }
  if (auto names = y.strings("image_names", decal)) {
    if (frames && static_cast<int>(names->size()) != *frames && !names->empty())
      y.fail("image_names", "has " + std::to_string(names->size()) + " names for " + std::to_string(*frames) + " frames");
    cal.image_names = *names;
  }
  if (auto o = y.matrix("per_view_outliers", false, rows, 1))
    for (int i = 0; i < o->rows; ++i) {
      const double v = o->at<double>(i);
      if (v < 0 || v != std::floor(v)) y.fail("per_view_outliers", "has an element that is not a count");
      cal.per_view_outliers.push_back(static_cast<int>(v));
    }

  // Native distortion model. Errors of the registry (unknown name, wrong parameter
  // count, unknown domain) carry no file name: add it.
  const auto rebuild = [&](const std::string& name, const std::vector<double>& p, const std::string& domain,
                           const cv::Point2d& centre) {
    try {
      cal.camera.distortion = make_distortion_model(name, p, domain_from_string(domain), centre);
    } catch (const InputError& e) {
      throw InputError(path, 0, std::string("distortion model: ") + e.what());
    }
  };
  const auto model = y.text("distortion_model", decal);
  if (model && *model != "none") {
    // A named model without its parameters is not "no distortion": refuse it.
    const std::vector<double> p = elements(*y.matrix("distortion_params", true, 1, -1));
    const std::string domain = y.text("distortion_domain", decal).value_or("normalized");
    cv::Point2d centre(0, 0);
    if (auto c = y.matrix("distortion_center", false, 1, 2)) centre = {c->at<double>(0), c->at<double>(1)};
    rebuild(*model, p, domain, centre);
  } else if (!model) {
    rebuild(opencv_coefficients_model(), cal.opencv8, "normalized", {0, 0});
  }

  if (const cv::FileNode c = y.node("correction"); !c.isNone()) {
    if (!c.isMap()) y.fail("correction", "is not a map");
    CorrectionStats s;
    const auto field = [&](const char* key) {
      const cv::FileNode n = c[key];
      if (n.isNone()) y.missing(std::string("correction.") + key);
      if (!n.isReal() && !n.isInt()) y.fail(std::string("correction.") + key, "is not a number");
      return static_cast<double>(n);
    };
    if (!c["kind"].isNone()) {
      if (!c["kind"].isString()) y.fail("correction.kind", "is not a string");
      s.kind = static_cast<std::string>(c["kind"]);
    }
    s.cai_radius_px = field("cai_radius_px");
    s.cai_points = static_cast<int>(field("cai_points"));
    s.moved_points = static_cast<int>(field("moved_points"));
    s.objective_before = field("objective_before");
    s.objective_after = field("objective_after");
    s.iterations = static_cast<int>(field("iterations"));
    cal.correction = s;
  }
  return cal;
}

}  // namespace

}  // namespace decal

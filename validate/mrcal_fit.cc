#include "validate/mrcal_fit.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/io/read_file.h"
#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/error.h"
#include "validate/subprocess.h"

namespace decal::validate {
namespace {

// Prints "RMS INLIERS OUTLIERS SPACING" of the solve stored in a .cameramodel, or "none".
const char* kResidualsScript = R"PY(
import sys
import numpy as np
import mrcal
m = mrcal.cameramodel(sys.argv[1])
oi = m.optimization_inputs()
if oi is None:
    print("none")
    sys.exit(0)
r = mrcal.residuals_chessboard(oi).reshape(-1, 2)
total = int(np.prod(oi['observations_board'].shape[:-1]))
print("%.17g %d %d %.17g" % (np.sqrt(np.sum(r * r) / len(r)), len(r), total - len(r),
                            oi['calibration_object_spacing']))
)PY";

std::string g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The message mrcal gave: its last stderr line (a Python exception), else stdout's.
std::string mrcal_message(const ProcessResult& r) {
  std::string m = last_line(r.err);
  if (m.empty()) m = last_line(r.out);
  return m.empty() ? "(no message)" : m;
}

// mrcal-calibrate-cameras writes the solved board deflection as a comment of the model,
// "# calobject_warp = [x y]" (in the object spacing's unit); absent when the warp was not solved for.
std::optional<cv::Vec2d> parse_calobject_warp(const std::string& model_text) {
  const std::string key = "# calobject_warp = [";
  const auto at = model_text.find(key);
  if (at == std::string::npos) return std::nullopt;
  std::istringstream in(model_text.substr(at + key.size()));
  cv::Vec2d w;
  if (!(in >> w[0] >> w[1]) || !std::isfinite(w[0]) || !std::isfinite(w[1])) return std::nullopt;
  return w;
}

// The object spacing of the command line mrcal-calibrate-cameras writes as the model's first
// comment, "# generated on DATE with   /usr/bin/mrcal-calibrate-cameras ... --object-spacing X ...".
std::optional<double> parse_object_spacing(const std::string& model_text) {
  const std::string line = model_text.substr(0, model_text.find('\n'));
  if (line.rfind("# generated", 0) != 0) return std::nullopt;
  static const std::regex spacing_re("--object-spacing[ =]+([-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(line, m, spacing_re)) return std::nullopt;
  const double v = std::strtod(m[1].str().c_str(), nullptr);
  return std::isfinite(v) && v > 0 ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

std::optional<double> metres_per_model_unit(double model_spacing, const Board& board) {
  double step = board.spacing;
  if (!(step > 0) && board.points.size() >= 2) step = cv::norm(board.points[1] - board.points[0]);
  if (!(step > 0) || !(model_spacing > 0) || !std::isfinite(model_spacing)) return std::nullopt;
  const double ratio = step * metres_per_unit(board.unit) / model_spacing;
  std::optional<double> best;
  for (double unit : {1.0, 0.01, 0.001, 0.0254})
    if (!best || std::abs(std::log(ratio / unit)) < std::abs(std::log(ratio / *best))) best = unit;
  if (std::abs(std::log(ratio / *best)) > std::log(1.5)) return std::nullopt;
  return best;
}

MrcalTools mrcal_tools_from_env() {
  MrcalTools t;
  if (const char* p = std::getenv("DECAL_MRCAL_PYTHON"); p && *p) t.python = p;
  if (const char* p = std::getenv("DECAL_MRCAL_CALIBRATE"); p && *p) t.calibrate = p;
  return t;
}

std::string shell_quote(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    if (a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,/=:") ==
        std::string::npos) {
      out += a;
    } else {
      out += '\'';
      for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    }
  }
  return out;
}

std::optional<ResidualStats> cameramodel_residuals(const std::string& path, const MrcalTools& tools,
                                                   std::string* why) {
  {  // Skip starting Python (~1 s) for files without a stored solve.
    if (read_whole_file(path).value_or("").find("optimization_inputs") == std::string::npos) {
      if (why) *why = path + ": no optimization_inputs";
      return std::nullopt;
    }
  }
  TempDir dir("decal-mrcal-rms");
  ProcessResult r;
  try {
    // It runs in its own directory: give it an absolute path.
    r = run_process({tools.python, "-c", kResidualsScript, std::filesystem::absolute(path).string()}, dir.path(),
                    tools.timeout_seconds);
  } catch (const InputError& e) {
    if (why) *why = e.what();
    return std::nullopt;
  }
  if (r.exit_code != 0) {
    if (why) *why = "mrcal's Python failed: " + mrcal_message(r);
    return std::nullopt;
  }
  std::istringstream in(r.out);
  std::string first;
  in >> first;
  if (first == "none") {
    if (why) *why = path + ": no optimization_inputs";
    return std::nullopt;
  }
  ResidualStats s;
  s.rms_px = std::strtod(first.c_str(), nullptr);
  if (!(in >> s.inliers >> s.outliers >> s.object_spacing)) {
    if (why) *why = "cannot parse the residuals printed by mrcal's Python";
    return std::nullopt;
  }
  return s;
}

MrcalFit read_mrcal_fit(const std::string& path, const MrcalTools& tools, std::string* why) {
  MrcalFit f;
  f.model_text = read_whole_file_or_throw(path);
  f.projector = make_mrcal_projector(f.model_text, path);
  f.calobject_warp = parse_calobject_warp(f.model_text);
  f.source = path;
  f.residuals = cameramodel_residuals(path, tools, why);
  if (f.residuals) f.object_spacing = f.residuals->object_spacing;
  else f.object_spacing = parse_object_spacing(f.model_text);
  return f;
}

MrcalFit run_mrcal_calibrate(const MrcalRunRequest& req, const MrcalTools& tools) {
  if (req.board.spacing <= 0)
    throw InputError(
        "mrcal-calibrate-cameras takes only equally spaced boards (--object-spacing); this board comes from "
        "--object-points: give mrcal's fit with --mrcal-model FIT.cameramodel");
  if (!(req.focal_px > 0)) throw InputError("mrcal-calibrate-cameras needs a positive --focal estimate");
  for (const std::string& p : {tools.python, tools.calibrate}) {
    std::ifstream probe(p);
    if (!probe) throw InputError(p, 0, "mrcal is not installed here (needed to fit the corners with mrcal; or give --mrcal-model)");
  }

  TempDir dir("decal-validate");
  // All corner sets as one camera's frames, renamed frameNNNNN.png in order.
  Observations all;
  all.width = req.board.width;
  all.height = req.board.height;
  int k = 0;
  for (const Observations& o : req.corners)
    for (View v : o.views) {
      char name[32];
      std::snprintf(name, sizeof name, "frame%05d.png", k++);
      v.name = name;
      all.views.push_back(std::move(v));
    }
  const std::string corners = dir.path() + "/corners.vnl";
  write_corners_vnl(corners, all, "corners for mrcal-calibrate-cameras, written by decal validate");

  const double spacing_m = req.board.spacing * metres_per_unit(req.board.unit);
  const std::vector<std::string> argv = {tools.python,
                                         tools.calibrate,
                                         "--corners-cache", corners,
                                         "--lensmodel", req.lensmodel,
                                         "--focal", g17(req.focal_px),
                                         "--object-spacing", g17(spacing_m),
                                         "--object-width-n", std::to_string(req.board.width),
                                         "--object-height-n", std::to_string(req.board.height),
                                         "--imagersize", std::to_string(req.image_size.width),
                                         std::to_string(req.image_size.height),
                                         "--outdir", dir.path()};
  std::vector<std::string> args = argv;
  if (req.flat_board) args.push_back("--skip-calobject-warp-solve");
  args.push_back("frame*.png");
  const ProcessResult r = run_process(args, dir.path(), tools.timeout_seconds);
  if (r.exit_code != 0)
    throw InputError("mrcal-calibrate-cameras failed (exit " + std::to_string(r.exit_code) + "): " + mrcal_message(r));
  const std::string model_path = dir.path() + "/camera-0.cameramodel";
  {
    std::ifstream probe(model_path);
    if (!probe) throw InputError("mrcal-calibrate-cameras wrote no camera-0.cameramodel: " + mrcal_message(r));
  }
  MrcalFit f;
  f.model_text = read_whole_file_or_throw(model_path);
  f.projector = make_mrcal_projector(f.model_text, "mrcal-calibrate-cameras' camera-0.cameramodel");
  f.calobject_warp = parse_calobject_warp(f.model_text);
  f.object_spacing = spacing_m;
  f.source = "mrcal-calibrate-cameras";
  f.command = shell_quote(args);
  // mrcal prints "## RMS error: X" on stderr after every solve; the last is the final one.
  static const std::regex rms_re("## RMS error: ([-+0-9.eE]+)");
  for (auto it = std::sregex_iterator(r.err.begin(), r.err.end(), rms_re); it != std::sregex_iterator(); ++it)
    f.reported_rms_px = std::strtod((*it)[1].str().c_str(), nullptr);
  f.residuals = cameramodel_residuals(model_path, tools);
  return f;
}

}  // namespace decal::validate

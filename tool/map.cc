// decal map: points through a calibration's camera model, as a shell filter.
//   --undistort  detected (distorted) pixel q_d -> ideal pin-hole pixel q_o = K x,
//                x = unproject(q_d) (analytic for poly-r-r2, Ma-Chen-Moore)
//   --distort    ideal pixel q_o -> distorted pixel q_d = project(K^-1 q_o)
//   --to-rays    pixel q -> unit camera-frame ray X = Camera::unproject(q) (past 90 degrees
//                off the axis for the models that see there)
//   --from-rays  camera-frame ray X (any length) -> pixel q = Camera::project(X)
// stdin: one "x y" (or "x y z" for --from-rays) per line (blank lines and '#' lines are
// passed over); stdout: one line per point with %.17g. A malformed line is exit 2
// "stdin:LINE: problem" and nothing is printed. A point outside the model's valid domain is
// exit 3: at once, naming the line, with nothing printed; with --keep-going it is written as
// "nan nan" ("nan nan nan" for rays), every other point is mapped, and exit 3 comes at the end
// with the count.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "core/io/bounded_line.h"
#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal map --calib CAL.yaml (--undistort | --distort | --to-rays | --from-rays)\n"
    "                 [--keep-going] < points.txt > mapped.txt\n"
    "\n"
    "Maps points through the calibration's native camera model.\n"
    "  --undistort: detected pixel -> ideal pin-hole pixel with the same camera matrix\n"
    "               (analytic for poly-r-r2; iterated to < 1e-9 px for the others).\n"
    "  --distort:   ideal pin-hole pixel -> detected pixel.\n"
    "  --to-rays:   detected pixel -> unit ray 'x y z' in the camera frame (z along the\n"
    "               optical axis; z <= 0 past 90 degrees off the axis, for the models that\n"
    "               see there: kannala-brandt, eucm, double-sphere).\n"
    "  --from-rays: ray 'x y z' in the camera frame (any length, not zero) -> detected pixel.\n"
    "  --keep-going: a point outside the model's valid domain is written as 'nan nan' ('nan\n"
    "               nan nan' for --to-rays) and the others are mapped; exit 3 at the end, with\n"
    "               the count on stderr.\n"
    "Input: one 'x y' pair per line ('x y z' for --from-rays; '#' lines and blank lines are\n"
    "skipped). Output: one line per point with 17 significant digits, written only when every\n"
    "line is well formed (and, without --keep-going, every point maps).\n"
    "Exit 2 on a malformed line (stdin:LINE: ...) or when stdout cannot be written, 3 when a\n"
    "point is outside the model's valid domain (where its radial map folds, or past the\n"
    "pin-hole plane's 90 degrees for --undistort and --distort).\n";

enum class Mode { Undistort, Distort, ToRays, FromRays };

struct Mapped {
  bool ok = false;
  double v[3] = {0, 0, 0};
};

Mapped map_point(const Calibration& cal, Mode mode, const double in[3]) {
  Mapped out;
  if (mode == Mode::ToRays) {
    const auto X = cal.camera.unproject({in[0], in[1]});
    if (!X) return out;
    out.ok = true;
    for (int k = 0; k < 3; ++k) out.v[k] = (*X)[k];
    return out;
  }
  std::optional<cv::Point2d> q;
  if (mode == Mode::Undistort) {
    const auto x = cal.unproject({in[0], in[1]});
    if (x) q = apply_K(cal.camera.K, *x);
  } else if (mode == Mode::Distort) {
    const cv::Point2d x = apply_K_inverse(cal.camera.K, {in[0], in[1]});
    q = cal.project({x.x, x.y, 1.0});
  } else {
    q = cal.camera.project(cv::Point3d(in[0], in[1], in[2]));
  }
  if (!q) return out;
  out.ok = true;
  out.v[0] = q->x;
  out.v[1] = q->y;
  return out;
}

int run(const std::vector<std::string>& argv) {
  const Args a("map", argv,
               {{"calib"}, {"undistort", 0}, {"distort", 0}, {"to-rays", 0}, {"from-rays", 0}, {"keep-going", 0}});
  a.require("calib");
  const int modes = a.has("undistort") + a.has("distort") + a.has("to-rays") + a.has("from-rays");
  if (modes != 1) throw InputError("decal map: give exactly one of --undistort, --distort, --to-rays, --from-rays");
  const Mode mode = a.has("undistort") ? Mode::Undistort
                    : a.has("distort") ? Mode::Distort
                    : a.has("to-rays") ? Mode::ToRays
                                       : Mode::FromRays;
  const bool keep_going = a.has("keep-going");
  const int n_in = mode == Mode::FromRays ? 3 : 2;
  const int n_out = mode == Mode::ToRays ? 3 : 2;
  const Calibration cal = read_calibration_yaml(a.get("calib"));
  const std::string model = cal.camera.distortion ? cal.camera.distortion->name() : "none";
  std::string out, line;
  std::vector<char> line_buf;
  long lineno = 0, points = 0, unmapped = 0;
  char buf[96];
  while (read_bounded_line(std::cin, line_buf, line, kMaxLineBytes, "stdin", lineno + 1)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::string tok[3], extra;
    bool read = true;
    for (int k = 0; k < n_in; ++k) read = read && static_cast<bool>(ss >> tok[k]);
    if (!read || (ss >> extra))
      throw InputError("stdin", lineno,
                       std::string(n_in == 3 ? "expected three numbers 'x y z'" : "expected two numbers 'x y'") +
                           ", got " + quote_input(line));
    double in[3] = {0, 0, 0};
    try {
      const char* names[3] = {"x", "y", "z"};
      for (int k = 0; k < n_in; ++k) in[k] = parse_double(tok[k], names[k]);
    } catch (const InputError& e) {
      throw InputError("stdin", lineno, e.what());
    }
    if (mode == Mode::FromRays && in[0] == 0 && in[1] == 0 && in[2] == 0)
      throw InputError("stdin", lineno, "the ray (0, 0, 0) has no direction");
    ++points;
    const Mapped m = map_point(cal, mode, in);
    if (!m.ok) {
      if (!keep_going) {
        std::string what;
        for (int k = 0; k < n_in; ++k) {
          std::snprintf(buf, sizeof buf, "%s%.17g", k ? ", " : "", in[k]);
          what += buf;
        }
        throw NumericalError("stdin:" + std::to_string(lineno) + ": " + (n_in == 3 ? "ray (" : "(") + what +
                             ") is outside the valid domain of model " + model);
      }
      ++unmapped;
      out += n_out == 3 ? "nan nan nan\n" : "nan nan\n";
      continue;
    }
    if (n_out == 3)
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", m.v[0], m.v[1], m.v[2]);
    else
      std::snprintf(buf, sizeof buf, "%.17g %.17g\n", m.v[0], m.v[1]);
    out += buf;
  }
  write_stdout(out);
  if (unmapped > 0) {
    std::fprintf(stderr, "decal: %ld of %ld points are outside the valid domain of model %s (written as nan)\n",
                 unmapped, points, model.c_str());
    return kExitNumerical;
  }
  return kExitOk;
}

const bool registered = register_command(
    {"map", "points through a calibration: undistort, distort, pixels to rays and back (stdin -> stdout)", kUsage, run});

}  // namespace
}  // namespace decal::tool

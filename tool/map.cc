// decal map: points through a calibration's distortion model, as a shell filter.
//   --undistort  detected (distorted) pixel q_d -> ideal pin-hole pixel q_o = K x,
//                x = unproject(q_d) (analytic for poly-r-r2, Ma-Chen-Moore)
//   --distort    ideal pixel q_o -> distorted pixel q_d = project(K^-1 q_o)
// stdin: one "x y" per line (blank lines and '#' lines are passed over); stdout: "x y"
// with %.17g. Nothing is printed unless every line maps: a malformed line is exit 2
// "stdin:LINE: problem", a point outside the model's valid domain exit 3.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "core/bounded_line.h"
#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal map --calib CAL.yaml (--undistort | --distort) < points.txt > mapped.txt\n"
    "\n"
    "Maps pixel coordinates through the calibration's native distortion model.\n"
    "  --undistort: detected pixel -> ideal pin-hole pixel with the same camera matrix\n"
    "               (analytic for poly-r-r2; iterated to < 1e-9 px for the others).\n"
    "  --distort:   ideal pin-hole pixel -> detected pixel.\n"
    "Input: one 'x y' pair per line ('#' lines and blank lines are skipped). Output: 'x y'\n"
    "with 17 significant digits, written only when every line maps.\n"
    "Exit 2 on a malformed line (stdin:LINE: ...) or when stdout cannot be written, 3 when a\n"
    "point is outside the model's valid domain (where its radial map folds).\n";

int run(const std::vector<std::string>& argv) {
  const Args a("map", argv, {{"calib"}, {"undistort", 0}, {"distort", 0}});
  a.require("calib");
  if (a.has("undistort") == a.has("distort")) throw InputError("decal map: give exactly one of --undistort, --distort");
  const bool undistort = a.has("undistort");
  const Calibration cal = read_calibration_yaml(a.get("calib"));
  std::string out, line;
  std::vector<char> line_buf;
  long lineno = 0;
  char buf[96];
  char msg[256];
  while (read_bounded_line(std::cin, line_buf, line, kMaxLineBytes, "stdin", lineno + 1)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::string xs, ys, extra;
    if (!(ss >> xs >> ys) || (ss >> extra))
      throw InputError("stdin", lineno, "expected two numbers 'x y', got " + quote_input(line));
    double px = 0, py = 0;
    try {
      px = parse_double(xs, "x");
      py = parse_double(ys, "y");
    } catch (const InputError& e) {
      throw InputError("stdin", lineno, e.what());
    }
    const cv::Point2d p(px, py);
    std::optional<cv::Point2d> q;
    if (undistort) {
      const auto x = cal.unproject(p);
      if (x) q = apply_K(cal.camera.K, *x);
    } else {
      const cv::Point2d x = apply_K_inverse(cal.camera.K, p);
      q = cal.project({x.x, x.y, 1.0});
    }
    if (!q) {
      std::snprintf(msg, sizeof msg, "stdin:%ld: (%.17g, %.17g) is outside the valid domain of model %s", lineno, p.x,
                    p.y, cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none");
      throw NumericalError(msg);
    }
    std::snprintf(buf, sizeof buf, "%.17g %.17g\n", q->x, q->y);
    out += buf;
  }
  write_stdout(out);
  return kExitOk;
}

const bool registered =
    register_command({"map", "undistort or distort pixel lists through a calibration (stdin -> stdout)", kUsage, run});

}  // namespace
}  // namespace decal::tool

// decal calibrate: corner files + board -> calibration YAML (DESIGN.md "Command line"),
// optionally the mrcal .cameramodel, a JSON report and diagnostic plots. The outputs are
// checked before the fit and written all or none (core/io/atomic_file.h) before the
// --max-rms gate is judged (exit 1 after writing).
#include <cmath>
#include <cstdio>
#include <iostream>

#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/io/cameramodel_io.h"
#include "core/io/corners_io.h"
#include "core/error.h"
#include "core/calibrate/calibrate.h"
#include "core/imaging/plots.h"
#include "tool/args.h"
#include "tool/calibrate_report.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal calibrate --corners FILE [--corners FILE ...] --board WxH\n"
    "                       (--spacing LEN | --object-points FILE [--units mm|cm|m|in])\n"
    "                       --image-size WxH -o OUT.yaml\n"
    "                       [--method decoupled|zhang] [--correction projective|paper] [--refine|--no-refine]\n"
    "                       [--model rational|division|poly-r2|poly-r2-r4|poly-r-r2|opencv8]\n"
    "                       [--cai-deg 25] [--focal PX] [--focal-weight W] [--board-warp]\n"
    "                       [--test-corners FILE] [--max-rms PX]\n"
    "                       [--cameramodel OUT.cameramodel] [--report OUT.json] [--plots DIR] [--quiet]\n"
    "\n"
    "Calibrates one camera from chessboard corners (corners.vnl, mrcal's format; several\n"
    "--corners files are concatenated) and writes the OpenCV-compatible YAML.\n"
    "  --method decoupled (default): Ricolfe-Viala 2013, distortion removed before the\n"
    "      pin-hole fit (--correction, --model rational|division|poly-*, --cai-deg, --focal).\n"
    "      A final joint refinement of everything follows (--refine, the default, chosen by the\n"
    "      accuracy table in README.md); --no-refine stops at the decoupled estimate.\n"
    "  --method zhang: Zhang 2000 closed form (with skew) + LM on the reprojection error with\n"
    "      --model poly-r2-r4 (default) | poly-r2 | poly-r-r2 (Ma-Chen-Moore, analytic inverse) | opencv8.\n"
    "  --focal-weight W (decoupled, --correction projective; default 0 = off): the paper's\n"
    "      focal-length constraint J_FL as a regulariser of the correction (see decal correct).\n"
    "  --board-warp: also estimates the board's bow in the final least squares (mrcal's\n"
    "      calobject_warp: z = kx (1 - xn^2) + ky (1 - yn^2) across the corners), written as\n"
    "      board_warp; for large or foam boards, which are never quite flat.\n"
    "Corners far beyond the robust noise level (5 sigma) are rejected and the fit repeated.\n"
    "--test-corners FILE: held-out views; each pose by PnP with the intrinsics fixed, the RMS\n"
    "      goes to test_reprojection_error.\n"
    "--max-rms PX: exit 1 when avg_reprojection_error exceeds PX (outputs are still written).\n"
    "--cameramodel: mrcal LENSMODEL_OPENCV8 model of the result. --report: JSON with every\n"
    "      number of the YAML plus per-view RMS, iterations, time. --plots DIR: residual and\n"
    "      distortion PNGs.\n"
    "Prints a summary on stdout unless --quiet. Exit 2 on bad input, 3 on a numerical failure\n"
    "(e.g. degenerate views, named in the message).\n";

Observations read_all_corners(const std::vector<std::string>& files, const Board& board, bool quiet) {
  Observations all;
  all.width = board.width;
  all.height = board.height;
  CornersReadOptions opt;
  opt.warn_skipped = !quiet;
  opt.min_views = files.size() > 1 ? 1 : 3;  // the total is checked below
  for (const auto& f : files) {
    Observations o = read_corners_vnl(f, board.width, board.height, opt);
    for (auto& v : o.views) all.views.push_back(std::move(v));
    for (auto& s : o.skipped) all.skipped.push_back(std::move(s));
  }
  if (all.views.size() < 3)
    throw InputError(files.front() + ": " + std::to_string(all.views.size()) +
                     " images with detections; calibration needs at least 3");
  return all;
}

// --focal-weight is an addition to DESIGN.md's CLI contract (core/correction/projective.h J_FL).
int run(const std::vector<std::string>& argv) {
  auto flags = board_flag_specs();
  flags.push_back({"corners", 1, true});
  for (const char* f : {"image-size", "o", "method", "correction", "model", "cai-deg", "focal", "focal-weight", "test-corners",
                        "max-rms", "cameramodel", "report", "plots"})
    flags.push_back({f});
  flags.push_back({"refine", 0});
  flags.push_back({"no-refine", 0});
  flags.push_back({"board-warp", 0});
  flags.push_back({"quiet", 0});
  const Args a("calibrate", argv, flags);
  a.require("corners");
  a.require("image-size");
  a.require("o");
  const Board board = board_from_args(a);
  const auto [w, h] = parse_size(a.get("image-size"), "--image-size");
  const bool quiet = a.has("quiet");

  CalibrateOptions opt;
  opt.method = a.get_or("method", "decoupled");
  if (opt.method != "decoupled" && opt.method != "zhang")
    throw InputError("--method: '" + opt.method + "' is not decoupled or zhang");
  opt.correction = a.get_or("correction", "projective");
  if (opt.correction != "projective" && opt.correction != "paper")
    throw InputError("--correction: '" + opt.correction + "' is not projective or paper");
  opt.model = a.get_or("model", "");
  if (a.has("refine") && a.has("no-refine")) throw InputError("give --refine or --no-refine, not both");
  if (a.has("no-refine")) opt.refine = false;  // otherwise CalibrateOptions' default (on)
  opt.board_warp = a.has("board-warp");
  opt.quiet = quiet;
  if (opt.method == "zhang")
    for (const char* f : {"correction", "refine", "no-refine", "cai-deg", "focal", "focal-weight"})
      if (a.has(f)) throw InputError(std::string("--") + f + " applies to --method decoupled only");
  if (a.has("cai-deg")) {
    opt.cai_deg = a.get_double("cai-deg");
    if (!(opt.cai_deg > 0 && opt.cai_deg < 90)) throw InputError("--cai-deg: must be in (0, 90) degrees");
  }
  if (a.has("focal")) {
    opt.focal_px = a.get_double("focal");
    if (!(*opt.focal_px > 0)) throw InputError("--focal: must be positive");
  }
  if (a.has("focal-weight")) {
    opt.focal_weight = a.get_double("focal-weight");
    if (!(std::isfinite(opt.focal_weight) && opt.focal_weight >= 0))
      throw InputError("--focal-weight: must be a finite number >= 0");
    if (opt.focal_weight > 0 && opt.correction != "projective")
      throw InputError("--focal-weight applies to --correction projective only");
  }
  std::optional<double> max_rms;
  if (a.has("max-rms")) {
    max_rms = a.get_double("max-rms");
    if (!(*max_rms > 0)) throw InputError("--max-rms: must be positive");
  }

  OutputTransaction outputs;  // every output checked before the fit; all written or none
  for (const auto& f : a.all("corners")) outputs.input(f, "--corners");
  for (const char* f : {"test-corners", "object-points"})
    if (a.has(f)) outputs.input(a.get(f), std::string("--") + f);
  outputs.output(a.get("o"), "-o");
  for (const char* f : {"cameramodel", "report"})
    if (a.has(f)) outputs.output(a.get(f), std::string("--") + f);
  outputs.check();

  const Observations obs = read_all_corners(a.all("corners"), board, quiet);
  Calibration cal = calibrate(board, obs, cv::Size(w, h), opt);
  if (a.has("test-corners")) {
    CornersReadOptions topt;
    topt.min_views = 1;
    topt.warn_skipped = !quiet;
    const Observations test = read_corners_vnl(a.get("test-corners"), board.width, board.height, topt);
    cal.test_rms = test_reprojection_rms(cal, board, test);
  }

  const std::string out = a.get("o");
  write_calibration_yaml(out, cal);
  if (a.has("cameramodel")) write_cameramodel_opencv8(a.get("cameramodel"), cal);
  if (a.has("report")) write_file_atomic(a.get("report"), format_calibrate_report_json(cal));
  if (a.has("plots")) write_plots(a.get("plots"), cal, board, obs);
  outputs.commit();

  if (!quiet) {
    std::printf("%s: method %s, model %s, %zu views, %d corners\n", out.c_str(), cal.method.c_str(),
                cal.distortion ? cal.distortion->name().c_str() : "none", cal.poses.size(), cal.used_points);
    std::printf("RMS %.4f px", cal.rms);
    if (cal.test_rms) std::printf(", test RMS %.4f px", *cal.test_rms);
    std::printf("\nfx %.4f fy %.4f cx %.4f cy %.4f\n", cal.K(0, 0), cal.K(1, 1), cal.K(0, 2), cal.K(1, 2));
  }
  if (max_rms && !(cal.rms <= *max_rms)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "quality gate failed: RMS %.4f px > --max-rms %.4f px (outputs written)", cal.rms,
                  *max_rms);
    throw GateFailure(buf);
  }
  return kExitOk;
}

const bool registered =
    register_command({"calibrate", "calibrate a camera from chessboard corners (YAML for OpenCV)", kUsage, run});

}  // namespace
}  // namespace decal::tool

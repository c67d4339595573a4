// decal correct: the decoupled method's point correction alone:
// detected corners -> corrected (pin-hole) corners, written as corners.vnl, plus an optional
// JSON report (tool/correct_report.h).
#include <cmath>
#include <iostream>

#include "core/correction/constraints.h"
#include "core/correction/paper.h"
#include "core/correction/projective.h"
#include "core/io/corners_io.h"
#include "core/pinhole/board_match.h"
#include "core/io/atomic_file.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/command.h"
#include "tool/correct_report.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal correct --corners FILE --board WxH (--spacing LEN | --object-points FILE [--units U])\n"
    "                     --image-size WxH -o CORRECTED.vnl [--correction projective|paper]\n"
    "                     [--cai-deg 25] [--focal PX] [--focal-weight W] [--report OUT.json] [--quiet]\n"
    "\n"
    "Corrects the detected corners so that every view obeys perspective geometry (Ricolfe-Viala\n"
    "2013 §III) and writes them as corners.vnl (same images, same missing corners).\n"
    "  projective (default): a distortion map with a centre plus one homography per view; the\n"
    "      corrected corners are H_v * p exactly (core/correction/projective.h).\n"
    "  paper: the paper's method: corners of the central area (incidence < --cai-deg from the\n"
    "      focal length --focal, or estimated from vanishing points) are held, the others moved\n"
    "      to minimise J = J_CR + J_ST + J_VP + J_HL + J_FL (NLopt L-BFGS).\n"
    "--cai-deg and --focal apply to --correction paper only.\n"
    "--focal-weight W (projective only; default 0 = off): adds the paper's focal-length\n"
    "      constraint J_FL as a regulariser: the focal length implied by each view's orthogonal\n"
    "      vanishing points (rows/columns, diagonals; principal point at the distortion centre)\n"
    "      must agree across views; W = 1 weighs 1 px of disagreement like 1 px of corner error.\n"
    "      Nearly fronto-parallel views are left out of it (warned); all of them -> exit 3.\n"
    "      Biased when the principal point is not at the distortion centre.\n"
    "--report OUT.json: CAI radius, corners held and moved, J per term before and after (the\n"
    "paper's five terms, px^2, evaluated on the detected and the corrected corners for both\n"
    "corrections), iterations, time, warnings.\n"
    "Exit 2 on bad input, 3 on a numerical failure (e.g. every view nearly fronto-parallel).\n";

int run(const std::vector<std::string>& argv) {
  auto flags = board_flag_specs();
  for (const char* f : {"corners", "image-size", "o", "correction", "cai-deg", "focal", "focal-weight", "report"}) flags.push_back({f});
  flags.push_back({"quiet", 0});
  const Args a("correct", argv, flags);
  a.require("corners");
  a.require("image-size");
  a.require("o");
  const Board board = board_from_args(a);
  const auto [w, h] = parse_size(a.get("image-size"), "--image-size");
  const cv::Size size(w, h);
  const std::string correction = a.get_or("correction", "projective");
  if (correction != "projective" && correction != "paper")
    throw InputError("--correction: '" + correction + "' is not projective or paper");
  const bool quiet = a.has("quiet");
  CornersReadOptions read_opt;
  read_opt.warn_skipped = !quiet;
  read_opt.image_size = size;
  read_opt.min_corners_per_view = kMinCornersProjective;
  const std::string corners_file = a.get("corners");
  OutputTransaction outputs;  // checked before the work; all written or none
  outputs.input(corners_file, "--corners");
  if (a.has("object-points")) outputs.input(a.get("object-points"), "--object-points");
  outputs.output(a.get("o"), "-o");
  if (a.has("report")) outputs.output(a.get("report"), "--report");
  outputs.check();
  const Observations obs = read_corners_vnl(corners_file, board.width, board.height, read_opt);
  refuse_board_mismatch(board, obs);

  CorrectReport report;
  report.correction = correction;
  report.corners_file = corners_file;
  report.image_size = size;
  report.views = static_cast<int>(obs.views.size());
  for (const View& v : obs.views) report.corners_present += v.count_present();

  Observations corrected;
  if (correction == "paper") {
    if (a.has("focal-weight")) throw InputError("--focal-weight applies to --correction projective only");
    PaperCorrectionOptions opt;
    opt.cai_deg = a.get_double_or("cai-deg", 25.0);
    if (a.has("focal")) opt.focal_px = a.get_double("focal");
    const PaperCorrection r = correct_paper(board, obs, size, opt);
    corrected = r.corrected;
    report.cai_deg = opt.cai_deg;
    report.stats = r.stats;
    report.before = r.before;
    report.after = r.after;
    report.warnings = r.warnings;
    for (int v : r.degenerate_views) report.degenerate_views.push_back(obs.views[v].name);
    report.seconds = r.seconds;
    report.focal_px = r.focal_px;
    report.focal_estimated = r.focal_estimated;
    report.focal_history = r.focal_history;
    report.focal_after = r.focal_after;
    report.stop_reason = r.stop_reason;
  } else {
    for (const char* f : {"cai-deg", "focal"})
      if (a.has(f)) throw InputError(std::string("--") + f + " applies to --correction paper only");
    ProjectiveOptions opt;
    if (a.has("focal-weight")) {
      opt.focal_weight = a.get_double("focal-weight");
      if (!(std::isfinite(opt.focal_weight) && opt.focal_weight >= 0))
        throw InputError("--focal-weight: must be a finite number >= 0");
    }
    const ProjectiveCorrection r = correct_projective(board, obs, size, opt);
    corrected = r.corrected;
    report.stats = r.stats;
    report.seconds = r.seconds;
    report.projective_model = r.model ? r.model->name() : "";
    report.projective_rms_px = r.rms_px;
    for (const auto& wmsg : r.warnings) report.warnings.push_back(wmsg);
    // the paper's terms on the detected and the corrected corners, for comparison, over the
    // corners present in both (the correction leaves out those it cannot place)
    Observations common = obs;
    int left_out = 0;
    for (size_t v = 0; v < obs.views.size(); ++v)
      for (size_t i = 0; i < obs.views[v].weights.size(); ++i)
        if (obs.views[v].weights[i] > 0 && !(corrected.views[v].weights[i] > 0)) {
          common.views[v].weights[i] = 0;
          ++left_out;
        }
    if (left_out > 0)
      report.warnings.push_back(std::to_string(left_out) +
                                " corners could not be corrected (outside the correction's domain): written as missing");
    const ProjectiveConstraints c(board, common, size);
    report.before = c.evaluate(c.pack(obs));
    report.after = c.evaluate(c.pack(corrected));
    for (size_t v = 0; v < obs.views.size(); ++v)
      if (c.degenerate_views()[v]) report.degenerate_views.push_back(obs.views[v].name);
  }
  if (!quiet)
    for (const auto& wmsg : report.warnings) std::cerr << "decal: warning: " << wmsg << "\n";

  write_corners_vnl(a.get("o"), corrected,
                    "decal correct --correction " + correction + ": corrected (pin-hole) corners of " + corners_file);
  if (a.has("report")) write_file_atomic(a.get("report"), format_correct_report_json(report));
  outputs.commit();
  if (!quiet)
    std::cerr << "decal: " << correction << " correction: " << report.stats.cai_points << " corners held, "
              << report.stats.moved_points << " moved, J " << report.before.total() << " -> "
              << report.after.total() << " px^2, " << report.seconds << " s\n";
  return kExitOk;
}

const bool registered = register_command(
    {"correct", "correct detected corners to perspective geometry (decoupled method step 1)", kUsage, run});

}  // namespace
}  // namespace decal::tool

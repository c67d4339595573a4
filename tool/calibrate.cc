// decal calibrate: corner files + board -> calibration YAML,
// optionally the mrcal .cameramodel, a JSON report and diagnostic plots. The outputs are
// checked before the fit and written all or none (core/io/atomic_file.h) before the
// --max-rms, --max-uncertainty and --min-coverage gates are judged (exit 1 after writing).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/calibrate/cameramodel_export.h"
#include "core/io/corners_io.h"
#include "core/io/ros_camera_info.h"
#include "core/error.h"
#include "core/calibrate/calibrate.h"
#include "core/camera/figures.h"
#include "core/calibrate/gates.h"
#include "core/calibrate/out_of_sample.h"
#include "core/camera/registry.h"
#include "core/imaging/image_set.h"
#include "core/plots/plots.h"
#include "tool/args.h"
#include "tool/calibrate_exports.h"
#include "tool/calibrate_flags.h"
#include "tool/calibrate_report.h"
#include "tool/calibrate_rig.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

// The --model line of the usage: auto and the registry's models, wrapped as the other lines.
std::string model_flag_usage() {
  constexpr size_t kWidth = 100;
  const std::string indent(32, ' ');
  std::string text = "                       [--model auto";
  size_t line_start = 0;
  for (const ModelInfo& m : model_registry()) {
    if (text.size() - line_start + 1 + m.name.size() > kWidth) {
      text += "|\n";
      line_start = text.size();
      text += indent + m.name;
    } else {
      text += "|" + m.name;
    }
  }
  return text + "]\n";
}

std::string usage() {
  return std::string(
    "usage: decal calibrate (--corners FILE [--corners FILE ...] --image-size WxH\n"
    "                        | --images IMAGE|DIR ... [--save-corners FILE] [--image-size WxH])\n"
    "                       --board WxH (--spacing LEN | --object-points FILE [--units mm|cm|m|in])\n"
    "                       | --board charuco:WxH --spacing LEN --marker LEN [--dictionary NAME]\n"
    "                       -o OUT.yaml\n"
    "                       [--method decoupled|zhang] [--correction projective|paper] [--refine|--no-refine]\n"
    ) + model_flag_usage() + std::string(
    "                       [--cai-deg 25] [--focal PX] [--focal-weight W] [--board-warp|--flat-board]\n"
    "                       [--test-corners FILE] [--cross-validate]\n"
    "                       [--max-rms PX] [--max-uncertainty PX] [--min-coverage F]\n"
    "                       [--for opencv|opencv-fisheye|ros|mrcal[,...]] [--max-export-error PX]\n"
    "                       [--cameramodel OUT.cameramodel] [--ros-camera-info OUT.yaml]\n"
    "                       [--report OUT.json] [--plots DIR] [--quiet]\n"
    "\n"
    "Calibrates one camera from chessboard corners (corners.vnl, mrcal's format; several\n"
    "--corners files are concatenated) and writes the OpenCV-compatible YAML.\n"
    "--images IMAGE... | DIR: detects the corners itself, as decal detect does (every\n"
    "      argument after --images that is not a flag is an image; a directory gives its\n"
    "      image files by name). The image size is the images' (all must share it; a given\n"
    "      --image-size must agree). --save-corners FILE keeps the detections as corners.vnl.\n"
    "      An image given twice (same file under another name or link, or the same bytes) is\n"
    "      an error (exit 2), as in decal detect.\n"
    "--board charuco:WxH: a ChArUco board of W x H squares (see decal detect); its (W-1) x (H-1)\n"
    "      inner corners are the board's, views partly out of the frame count.\n"
    "  --model auto (the default when neither --model nor --method is given): the method and\n"
    "      model are chosen among decoupled/division, zhang/opencv8 and zhang/kannala-brandt by\n"
    "      their held-out error over views (2-fold cross-validation on even / odd views, leave one\n"
    "      out below 8 views); a candidate that fails (corners past 90 deg, a start that fails) is\n"
    "      skipped, and when all fail the first one's error is reported. Where zhang/kannala-brandt\n"
    "      wins, zhang/kannala-brandt-prism is scored on the same folds and replaces it when its\n"
    "      held-out error is 1 % lower. The board's bow (see\n"
    "      --board-warp) is estimated when it lowers the chosen one's held-out error by 1 %;\n"
    "      --flat-board keeps the board flat, --board-warp always estimates it. The YAML's\n"
    "      model_selection says what was chosen over what (the summary too). --method M alone\n"
    "      keeps M's default model, with a flat board unless --board-warp.\n"
    "  --method decoupled: Ricolfe-Viala 2013, distortion removed before the\n"
    "      pin-hole fit (--correction, --model rational|division|poly-*, --cai-deg, --focal).\n"
    "      A final joint refinement of everything follows (--refine, the default, chosen by the\n"
    "      accuracy table in README.md); --no-refine stops at the decoupled estimate.\n"
    "  --method zhang: Zhang 2000 closed form (with skew) + LM on the reprojection error with\n"
    "      --model poly-r2-r4 (default) | poly-r2 | poly-r-r2 (Ma-Chen-Moore, analytic inverse) | opencv8\n"
    "      | kannala-brandt (OpenCV's fisheye law; the YAML adds its exact fisheye_camera_matrix\n"
    "      and fisheye_distortion_coefficients for cv::fisheye) | double-sphere (Usenko et al.\n"
    "      2018: xi alpha) | eucm (Khomenko et al. 2016: alpha beta) | kannala-brandt-prism\n"
    "      (kannala-brandt with decentring p1 p2 and thin prism s1..s4 in the fisheye plane: a\n"
    "      lens not radial about one centre): fisheye laws on rays, past\n"
    "      90 deg too, skew 0, started from their best fit to the equidistant law.\n"
    "  --focal-weight W (decoupled, --correction projective; default 0 = off): the paper's\n"
    "      focal-length constraint J_FL as a regulariser of the correction (see decal correct).\n"
    "  --board-warp: also estimates the board's bow in the final least squares (mrcal's\n"
    "      calobject_warp: z = kx (1 - xn^2) + ky (1 - yn^2) across the corners), written as\n"
    "      board_warp; for large or foam boards, which are never quite flat.\n"
    "--spacing LEN: with a unit (25mm), or a bare number in the unit of --units.\n"
    "Corner files are checked against the board and --image-size: a corner off the imager, an\n"
    "image in two files, the same file twice, the same corners under two names, a view of\n"
    "fewer than 8 corners (4 for zhang) or one whose corners do not fit the board are errors\n"
    "(exit 2). Level '-' = ignored (mrcal).\n"
    "Corners far beyond the robust noise level (5 sigma) are rejected and the fit repeated.\n"
    "--test-corners FILE: held-out views; each pose by PnP on the corners' rays, then refined\n"
    "      with the intrinsics fixed. test_reprojection_error: RMS over the test corners within\n"
    "      the training's outlier rule (5 sigma of the test residuals' own MAD); test_outliers:\n"
    "      corners beyond it; test_reprojection_error_all: RMS over every test corner.\n"
    "--cross-validate: also calibrates the even and the odd views alone (same options, method\n"
    "      and model) and writes cross_validation: halves_diff_rms_px, halves_diff_max_px (the\n"
    "      two models' difference over the corners' convex hull after the best-aligning\n"
    "      rotation, as mrcal's projection_diff) and heldout_rms_px (each half's model on the\n"
    "      other half's corners, as --test-corners). About 2x the time.\n"
    "--max-rms PX: exit 1 when avg_reprojection_error exceeds PX (outputs are still written).\n"
    "--max-uncertainty PX: exit 1 when the median projection 1-sigma over the observed region\n"
    "      (projection_uncertainty_px[1]: the corners' noise propagated to the projection of rays,\n"
    "      as mrcal's projection_uncertainty) exceeds PX. --min-coverage F: exit 1 when\n"
    "      imager_coverage (fraction of the cells of a 10x10 grid over the image holding a used\n"
    "      corner, of the cells with a projection) is below F. Outputs are written first, as for\n"
    "      --max-rms; every failed gate is named on stderr, one line each. The summary on stdout\n"
    "      ends with the figures they judge ('projection uncertainty: ...', 'coverage: ...').\n"
    "--for CONSUMER[,...] (repeatable): the programs that load the exports: opencv (camera_matrix/\n"
    "      distortion_coefficients), opencv-fisheye (the fisheye keys), ros (--ros-camera-info), mrcal\n"
    "      (--cameramodel). --model auto then chooses only among the models all of them load exactly\n"
    "      (opencv, mrcal: opencv8; opencv-fisheye: kannala-brandt; ros: either), and the summary and\n"
    "      model_selection say what that gave up in held-out error against the unrestricted choice.\n"
    "      Warnings and --max-export-error then judge those consumers' exports only.\n"
    "Each export that is a fit of the native model prints its error over the observed region\n"
    "      (\"export ...: RMS, max px\"), and one warning on stderr naming what holds the lens\n"
    "      better when its max exceeds 2x the RMS. --max-export-error PX: exit 1 when an export's\n"
    "      max error exceeds PX (outputs written first, as for --max-rms).\n"
    "--cameramodel: mrcal model of the result: LENSMODEL_OPENCV8, or when corners reach 80 deg\n"
    "      with a model that sees past 90, or OPENCV8's fit errs by more than 2x the RMS,\n"
    "      LENSMODEL_SPLINED_STEREOGRAPHIC fitted over the observed region (its error in the\n"
    "      file's comments cameramodel_fit_rms_px / _max_px). --report: JSON with every\n"
    "      number of the YAML plus per-view RMS, iterations, time. --plots DIR: residual and\n"
    "      distortion PNGs, uncertainty.png. --ros-camera-info: ROS camera_info YAML (camera_calibration_parsers'\n"
    "      format; distortion_model rational_polynomial = the YAML's 8 coefficients, or\n"
    "      equidistant = kannala-brandt's k1..k4 exactly, or the fisheye keys' fit when it errs\n"
    "      less as image_geometry reads it; P = [K|0]),\n"
    "      camera_name from OUT.yaml's file name.\n"
    "Prints a summary on stdout unless --quiet. Exit 2 on bad input, 3 on a numerical failure\n"
    "(e.g. degenerate views, named in the message).\n");
}

// Detections from --images: as many views as the corner-file reader demands of corner files.
const Observations& enough_views(const Observations& obs) {
  const int needed = CornersReadOptions{}.min_views;
  if (static_cast<int>(obs.views.size()) < needed)
    throw InputError("--images: the board was found in " + std::to_string(obs.views.size()) + " of " +
                     std::to_string(obs.views.size() + obs.skipped.size()) + " images; calibration needs at least " +
                     std::to_string(needed));
  return obs;
}

// The summary on stdout: the figures' phrases (core/camera/figures.h) between the header and
// the model selection and camera lines.
void print_summary(const std::string& out, const Calibration& cal) {
  std::printf("%s: method %s, model %s, %zu views", out.c_str(), cal.method.c_str(),
              cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none", cal.poses.size());
  std::fputs(format_summary_phrases(cal).c_str(), stdout);
  if (const auto& sel = cal.model_selection) {
    std::printf("\nmodel auto: %s %.4f px", sel->chosen.c_str(), sel->chosen_score);
    if (!sel->runner_up.empty())
      std::printf(", runner-up %s %s%.4f px", sel->runner_up.c_str(), sel->runner_up_score_is_bound ? ">= " : "",
                  sel->runner_up_score);
    std::printf(" (held-out RMS); board bow %s (%s)", sel->board_warp_estimated ? "estimated" : "not estimated",
                sel->board_warp_rule.c_str());
  }
  std::printf("\nfx %.4f fy %.4f cx %.4f cy %.4f\n", cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2),
              cal.camera.K(1, 2));
  std::fputs(format_gate_figures(cal).c_str(), stdout);
}

// --method, --model, --correction and the rest: CalibrateOptions, checked.
CalibrateOptions calibrate_options(const Args& a) {
  CalibrateOptions opt;
  opt.method = a.get_or("method", opt.method);
  opt.correction = a.get_or("correction", opt.correction);
  // Neither --model nor --method: the data chooses (--model auto).
  opt.model = a.get_or("model", a.has("method") ? "" : kAutoModel);
  if (is_auto_model(opt) && a.has("method"))
    throw InputError("--model auto chooses the method too: give --model auto or --method, not both");
  if (a.has("refine") && a.has("no-refine")) throw InputError("give --refine or --no-refine, not both");
  if (a.has("no-refine")) opt.refine = false;  // otherwise CalibrateOptions' default (on)
  opt.board_warp = a.has("board-warp");
  if (opt.board_warp && a.has("flat-board")) throw InputError("give --board-warp or --flat-board, not both");
  opt.select_board_warp = is_auto_model(opt) && !opt.board_warp && !a.has("flat-board");
  if (opt.method == "zhang")
    for (const char* f : {"correction", "refine", "no-refine", "cai-deg", "focal", "focal-weight"})
      if (a.has(f)) throw InputError(std::string("--") + f + " applies to --method decoupled only");
  if (a.has("cai-deg")) opt.cai_deg = a.get_double("cai-deg");
  if (a.has("focal")) opt.focal_px = a.get_double("focal");
  if (a.has("focal-weight")) opt.focal_weight = a.get_double("focal-weight");
  validate_options(opt);
  return opt;
}

// --max-rms, --max-uncertainty, --min-coverage, each checked as it is read.
std::vector<GateLimit> gate_limits(const Args& a) {
  std::vector<GateLimit> limits;
  for (Gate gate : kGates)
    if (a.has(gate_flag(gate))) {
      limits.push_back({gate, a.get_double(gate_flag(gate))});
      check_gate_limit(limits.back());
    }
  return limits;
}

// -o and the optional outputs, each written atomically (committed by the caller's transaction);
// the exports' fits first (the YAML carries their errors). Returns the exports' fits.
std::vector<ExportFit> write_outputs(const Args& a, Calibration& cal, const Board& board, const Observations& obs) {
  const std::string out = a.get("o");
  std::optional<CameramodelExport> cameramodel;
  std::optional<RosDistortion> ros;
  // The ROS figures always (cheap), so that the YAML is the same whatever else is written; the
  // .cameramodel's in its own comment lines only (its splined fit is the slow part).
  if (a.has("cameramodel")) cameramodel = cameramodel_export(cal, obs);
  const RosDistortion ros_fit = ros_distortion(cal, obs);
  cal.ros_fit_rms_px = ros_fit.rms_px;
  cal.ros_fit_max_px = ros_fit.max_px;
  if (a.has("ros-camera-info")) ros = ros_fit;
  const auto fits = export_fits(cal, ros, cameramodel);
  write_calibration_yaml(out, cal);
  if (cameramodel) write_file_atomic(a.get("cameramodel"), cameramodel->text);
  if (ros)
    write_ros_camera_info(a.get("ros-camera-info"), cal, std::filesystem::path(out).stem().string(), std::nullopt, ros);
  if (a.has("save-corners"))
    write_corners_vnl(a.get("save-corners"), obs,
                      "decal " DECAL_VERSION " calibrate --images: " + std::to_string(board.width) + "x" +
                          std::to_string(board.height) + ", " + std::to_string(obs.views.size()) + " of " +
                          std::to_string(obs.views.size() + obs.skipped.size()) + " images with the board");
  if (a.has("report")) write_file_atomic(a.get("report"), format_calibrate_report_json(cal));
  if (a.has("plots")) write_plots(a.get("plots"), cal, board, obs);
  return fits;
}

int run(const std::vector<std::string>& argv) {
  if (wants_rig(argv)) return run_rig(argv);
  const Args a("calibrate", argv, calibrate_flags(), /*allow_positionals=*/true);
  const bool from_images = a.has("images");
  if (from_images == a.has("corners")) throw InputError("decal calibrate: give --corners FILE or --images IMAGE..., one of them");
  if (!from_images && !a.positionals().empty())
    throw InputError("decal calibrate: unexpected argument '" + a.positionals().front() + "' (see 'decal help calibrate')");
  if (!from_images && a.has("save-corners")) throw InputError("--save-corners goes with --images");
  if (!from_images) a.require("image-size");
  a.require("o");
  const Board board = board_from_args(a);
  const bool quiet = a.has("quiet");
  std::optional<cv::Size> given_size;
  if (a.has("image-size")) {
    const auto [gw, gh] = parse_size(a.get("image-size"), "--image-size");
    given_size = cv::Size(gw, gh);
  }
  CalibrateOptions opt = calibrate_options(a);
  const std::vector<Consumer> consumers = apply_for(a, opt);
  const std::vector<GateLimit> gates = gate_limits(a);

  std::vector<std::string> image_paths;
  if (from_images) {
    std::vector<std::string> paths = a.all("images");
    paths.insert(paths.end(), a.positionals().begin(), a.positionals().end());
    image_paths = expand_image_paths(paths);
  }
  OutputTransaction outputs;  // every output checked before the fit; all written or none
  for (const auto& f : a.all("corners")) outputs.input(f, "--corners");
  for (const auto& f : image_paths) outputs.input(f, "--images");
  for (const char* f : {"test-corners", "object-points"})
    if (a.has(f)) outputs.input(a.get(f), std::string("--") + f);
  outputs.output(a.get("o"), "-o");
  for (const char* f : {"cameramodel", "report", "ros-camera-info", "save-corners"})
    if (a.has(f)) outputs.output(a.get(f), std::string("--") + f);
  if (a.has("plots")) {
    outputs.folder(a.get("plots"), "--plots");
    for (const char* f : {"residuals.png", "residual_magnitude.png", "distortion.png", "uncertainty.png"})
      outputs.output((std::filesystem::path(a.get("plots")) / f).string(), "--plots");
  }
  outputs.check();

  // Detection after every flag and output is checked (it is the slow part).
  std::optional<ImageSet> images;
  if (from_images) {
    images = detect_image_set(image_paths, board, quiet);
    if (given_size && *given_size != images->size)
      throw InputError("--image-size " + a.get("image-size") + " disagrees with the images' " +
                       std::to_string(images->size.width) + "x" + std::to_string(images->size.height));
  }
  const cv::Size image_size = images ? images->size : *given_size;
  const Observations obs =
      images ? enough_views(images->observations)
             : read_corners_files(a.all("corners"), board.width, board.height, corner_checks(image_size, opt.method, !quiet));
  Calibration cal = calibrate(board, obs, image_size, opt);
  if (!quiet)
    for (const auto& warning : cal.warnings) std::fprintf(stderr, "decal: warning: %s\n", warning.c_str());
  OutOfSample checks;
  if (a.has("test-corners")) checks.test_corners_path = a.get("test-corners");
  checks.cross_validate = a.has("cross-validate");
  checks.warn_skipped = !quiet;
  add_out_of_sample(cal, board, obs, image_size, opt, checks);

  if (cal.model_selection && !consumers.empty()) cal.model_selection->for_consumers = consumers_text(consumers);
  const std::vector<ExportFit> fits = write_outputs(a, cal, board, obs);
  outputs.commit();
  judge_export_fits(cal, fits, consumers);

  const std::string out = a.get("o");
  if (!quiet) warn_export_fits(cal, fits, consumers);
  if (!quiet) print_summary(out, cal);
  if (!quiet) print_export_fits(cal, fits);
  judge_gates(cal, gates);
  return kExitOk;
}

const bool registered =
    register_command({"calibrate", "calibrate a camera from chessboard corners (YAML for OpenCV)",
                      usage() + kRigUsage, run});

}  // namespace
}  // namespace decal::tool

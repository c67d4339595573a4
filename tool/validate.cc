// decal validate: cross-check a calibration against mrcal's fit of the same corners.
#include <iostream>

#include "core/calibrate/mrcal_check.h"
#include "core/error.h"
#include "core/io/output_plan.h"
#include "core/os/plugin.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal validate --calib CAL.yaml|MODEL.cameramodel --corners FILE [--corners FILE ...] BOARD\n"
    "                      --image-size WxH [--mrcal-model FIT.cameramodel | --lensmodel MRCAL_LENSMODEL]\n"
    "                      [--tolerance-px 0.5] [--mrcal-flat-board] [--mrcal-timeout 600]\n"
    "                      [--report OUT.json] [--plots DIR]\n"
    "\n"
    "Compares the model in --calib (decal's YAML: its native model; or any mrcal .cameramodel) with\n"
    "mrcal's fit of the same corners: --mrcal-model FILE, or else mrcal-calibrate-cameras is run\n"
    "(/usr/bin/python3; lens model --lensmodel, default\n"
    "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=F, F covering the imager).\n"
    "The projection difference is computed as mrcal.projection_diff does (60-wide grid, implied\n"
    "rotation fitted in the central focus circle of radius min(W,H)/6): imager_diff_rms_px/max;\n"
    "and with the rotation fitted over the convex hull of the observed corners: observed_diff_*.\n"
    "Verdict: pass when observed_diff_rms_px <= --tolerance-px (exit 0), else exit 1.\n"
    "mrcal solves for the board's bow (calobject_warp) by default; decal only with calibrate\n"
    "--board-warp, so a bowed board shows as a difference (the report and summary give mrcal's bow).\n"
    "--mrcal-flat-board runs mrcal with --skip-calobject-warp-solve: the lens models alone.\n"
    "The bow is reported in mm whatever unit mrcal solved in: a --mrcal-model's unit is that of\n"
    "its object spacing (read from the model) against --spacing; when it cannot be told, no bow.\n"
    "--mrcal-timeout S (default 600, 0 = none): mrcal's tools still running after S seconds are\n"
    "stopped (their process group), exit 2. SIGTERM, SIGINT, SIGHUP stop mrcal the same way;\n"
    "the temporary directory is removed before validate ends by the signal.\n"
    "\n"
    "BOARD: --board WxH and --spacing LEN (mm|cm|m|in), or --object-points FILE [--units U]\n"
    "       (a board from --object-points needs --mrcal-model: mrcal takes only uniform boards)\n"
    "  --report OUT.json   every figure (imager_diff_rms_px, observed_diff_rms_px, delta_fx, ...)\n"
    "  --plots DIR         validate_diff_observed.png, validate_diff_imager.png (heat maps),\n"
    "                      mrcal_fit.cameramodel (mrcal's model)\n"
    "Environment: DECAL_MRCAL_PYTHON, DECAL_MRCAL_CALIBRATE override /usr/bin/python3 and\n"
    "/usr/bin/mrcal-calibrate-cameras.\n"
    "\n"
    "Rigs: decal validate --rig RIG.yaml --corners FILE [--corners FILE ...] --camera GLOB --camera GLOB ... BOARD\n"
    "                      [--lensmodel LENSMODEL_OPENCV8] [--tolerance-px 0.5] [--max-rotation-deg 0.1]\n"
    "                      [--max-translation 1] [--mrcal-flat-board] [--mrcal-timeout 600]\n"
    "  runs mrcal-calibrate-cameras once with the globs (one per camera, in the rig's order: frames\n"
    "  paired by the number in the image names, as decal calibrate pairs them; --object-spacing in\n"
    "  the board's unit), then compares each camera's own RIG-camN.yaml with mrcal's camera-N model\n"
    "  as above (one line per camera), and each camera's extrinsic relative to camera 0 (one line\n"
    "  each): rotation difference (deg) and translation difference (board's unit).\n"
    "  Pass when every camera passes --tolerance-px and every extrinsic is within\n"
    "  --max-rotation-deg and --max-translation (board's unit).\n"
    "Exit: 0 pass, 1 verdict failed, 2 bad input or mrcal missing/failed (mrcal's message), 3 numerical.\n";

int run_rig(const Args& args) {
  MrcalRigCheckRequest o;
  o.rig_path = args.get("rig");
  args.require("corners");
  o.corners_paths = args.all("corners");
  args.require("camera");
  o.camera_globs = args.all("camera");
  o.board = board_from_args(args);
  for (const char* flag : {"calib", "image-size", "mrcal-model", "report", "plots"})
    if (args.has(flag)) throw InputError(std::string("decal validate --rig: --") + flag + " does not apply to a rig");
  if (args.has("lensmodel")) o.lensmodel = args.get("lensmodel");
  o.tolerance_px = args.get_double_or("tolerance-px", o.tolerance_px);
  o.max_rotation_deg = args.get_double_or("max-rotation-deg", o.max_rotation_deg);
  o.max_translation = args.get_double_or("max-translation", o.max_translation);
  if (!(o.tolerance_px > 0)) throw InputError("decal validate: --tolerance-px must be positive");
  if (!(o.max_rotation_deg > 0)) throw InputError("decal validate: --max-rotation-deg must be positive");
  if (!(o.max_translation > 0)) throw InputError("decal validate: --max-translation must be positive");
  o.mrcal_flat_board = args.has("mrcal-flat-board");
  o.mrcal_timeout_seconds = args.get_double_or("mrcal-timeout", o.mrcal_timeout_seconds);
  if (!(o.mrcal_timeout_seconds >= 0)) throw InputError("--mrcal-timeout: must be a number of seconds >= 0 (0 = none)");
  const std::string file = "libdecal_validate.so";
  std::string error;
  void* handle = open_decal_module(file, error);
  const auto entry = reinterpret_cast<MrcalRigCheckEntry>(decal_module_symbol(handle, file, kMrcalRigCheckEntry, error));
  if (!entry) throw InputError("decal validate: " + error);
  MrcalRigCheckVerdict r;
  entry(&o, &r);
  for (const std::string& line : r.lines) std::cout << line << '\n';
  std::cout << std::flush;
  if (!r.pass) throw GateFailure("validate --rig: a camera or an extrinsic exceeds its tolerance");
  return kExitOk;
}

int run(const std::vector<std::string>& argv) {
  std::vector<FlagSpec> spec = board_flag_specs();
  for (const FlagSpec& f : std::vector<FlagSpec>{{"calib"},
                                                 {"corners", 1, true},
                                                 {"image-size"},
                                                 {"mrcal-model"},
                                                 {"lensmodel"},
                                                 {"tolerance-px"},
                                                 {"report"},
                                                 {"plots"},
                                                 {"mrcal-flat-board", 0},
                                                 {"mrcal-timeout"},
                                                 {"rig"},
                                                 {"camera", 1, true},
                                                 {"max-rotation-deg"},
                                                 {"max-translation"}})
    spec.push_back(f);
  const Args args("validate", argv, spec);
  if (args.has("rig")) return run_rig(args);
  if (args.has("camera") || args.has("max-rotation-deg") || args.has("max-translation"))
    throw InputError("decal validate: --camera, --max-rotation-deg and --max-translation need --rig");
  MrcalCheckRequest o;
  o.calib_path = args.get("calib");
  args.require("corners");
  o.corners_paths = args.all("corners");
  o.board = board_from_args(args);
  const auto [w, h] = parse_size(args.get("image-size"), "--image-size");
  o.image_size = cv::Size(w, h);
  if (args.has("mrcal-model") && args.has("lensmodel"))
    throw InputError("decal validate: give --mrcal-model or --lensmodel, not both");
  if (args.has("mrcal-model")) o.mrcal_model_path = args.get("mrcal-model");
  if (args.has("lensmodel")) o.lensmodel = args.get("lensmodel");
  o.tolerance_px = args.get_double_or("tolerance-px", 0.5);
  if (!(o.tolerance_px > 0)) throw InputError("decal validate: --tolerance-px must be positive");
  if (args.has("report")) o.report_path = args.get("report");
  if (args.has("plots")) o.plots_dir = args.get("plots");
  o.mrcal_flat_board = args.has("mrcal-flat-board");
  o.mrcal_timeout_seconds = args.get_double_or("mrcal-timeout", o.mrcal_timeout_seconds);
  if (!(o.mrcal_timeout_seconds >= 0)) throw InputError("--mrcal-timeout: must be a number of seconds >= 0 (0 = none)");
  if (o.mrcal_flat_board && o.mrcal_model_path)
    throw InputError("decal validate: --mrcal-flat-board applies to the mrcal run, not to --mrcal-model");
  OutputPlan plan;  // checked before the mrcal run, the slow part
  plan.input(o.calib_path, "--calib");
  for (const auto& f : o.corners_paths) plan.input(f, "--corners");
  if (o.mrcal_model_path) plan.input(*o.mrcal_model_path, "--mrcal-model");
  if (o.report_path) plan.output(*o.report_path, "--report");
  if (o.plots_dir) {
    plan.folder(*o.plots_dir, "--plots");
    for (const char* f : {"validate_diff_observed.png", "validate_diff_imager.png", "mrcal_fit.cameramodel"})
      plan.output(*o.plots_dir + "/" + f, "--plots");
  }
  plan.check();
  // libdecal_validate.so (with mrcal) is loaded only here: see core/os/plugin.h.
  const std::string file = "libdecal_validate.so";
  std::string error;
  void* handle = open_decal_module(file, error);
  const auto entry = reinterpret_cast<MrcalCheckEntry>(decal_module_symbol(handle, file, kMrcalCheckEntry, error));
  if (!entry) throw InputError("decal validate: " + error);
  MrcalCheckVerdict r;
  entry(&o, &r);
  std::cout << r.summary << std::endl;
  if (!r.pass)
    throw GateFailure("validate: observed-region projection difference " + std::to_string(r.observed_rms_px) +
                      " px exceeds --tolerance-px " + std::to_string(o.tolerance_px));
  return kExitOk;
}

const bool registered = register_command({"validate", "cross-check a calibration against mrcal's fit", kUsage, run});

}  // namespace
}  // namespace decal::tool

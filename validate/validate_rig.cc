// decal validate --rig: the rig cross-check of core/calibrate/mrcal_check.h (formulas there).
// mrcal-calibrate-cameras runs once on all corners with the rig's globs (it pairs frames by the
// number in the image names, as decal does) and --object-spacing in the board's unit; then each
// camera goes through run_validation with camera-N.cameramodel as its --mrcal-model, and each
// extrinsic is compared after both rigs are expressed relative to camera 0.
#include <fnmatch.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io/corners_io.h"
#include "core/io/read_file.h"
#include "core/rig/rig_yaml_read.h"
#include "validate/subprocess.h"
#include "validate/validate.h"

namespace decal::validate {
namespace {

std::string g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// rt_cam_ref of a .cameramodel: its "extrinsics": [r0, r1, r2, t0, t1, t2].
Pose cameramodel_extrinsics(const std::string& text, const std::string& path) {
  static const std::regex re("['\"]extrinsics['\"]\\s*:\\s*\\[([^\\]]*)\\]");
  std::smatch m;
  if (!std::regex_search(text, m, re)) throw InputError(path, 0, "no extrinsics in mrcal's model");
  std::string list = m[1].str();
  for (char& c : list)
    if (c == ',') c = ' ';
  std::istringstream in(list);
  Pose p;
  if (!(in >> p.rvec[0] >> p.rvec[1] >> p.rvec[2] >> p.tvec[0] >> p.tvec[1] >> p.tvec[2]))
    throw InputError(path, 0, "malformed extrinsics in mrcal's model");
  return p;
}

cv::Matx33d rotation(const Pose& p) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  return R;
}

void run_rig_validation(const MrcalRigCheckRequest& req, const MrcalTools& tools, MrcalRigCheckVerdict& verdict) {
  const Rig rig = read_rig_yaml(req.rig_path);
  const int n = static_cast<int>(rig.cameras.size());
  if (static_cast<int>(req.camera_globs.size()) != n)
    throw InputError(req.rig_path, 0,
                     "the rig has " + std::to_string(n) + " cameras but " + std::to_string(req.camera_globs.size()) +
                         " --camera globs were given (one per camera, in the rig's order)");
  if (req.board.spacing <= 0) throw InputError("decal validate --rig: mrcal needs an equally spaced board (--spacing)");
  const cv::Size size(rig.cameras[0].calibration.camera.image_width, rig.cameras[0].calibration.camera.image_height);
  for (const RigCamera& c : rig.cameras)
    if (c.calibration.camera.image_width != size.width || c.calibration.camera.image_height != size.height)
      throw InputError(req.rig_path, 0, "camera " + c.name + ": mrcal-calibrate-cameras takes one image size for all cameras");
  for (const std::string& p : {tools.python, tools.calibrate})
    if (!std::ifstream(p)) throw InputError(p, 0, "mrcal is not installed here (needed to fit the corners with mrcal)");

  TempDir dir("decal-validate-rig");
  // All corners in one file under their own names (mrcal matches the globs against them);
  // each camera's views also in a file of its own, for its observed region.
  Observations all;
  all.width = req.board.width;
  all.height = req.board.height;
  std::vector<Observations> per_camera(n, all);
  for (const std::string& p : req.corners_paths)
    for (const View& v : read_corners_vnl(p, req.board.width, req.board.height).views) {
      all.views.push_back(v);
      for (int i = 0; i < n; ++i)
        if (fnmatch(req.camera_globs[i].c_str(), v.name.c_str(), 0) == 0) per_camera[i].views.push_back(v);
    }
  for (int i = 0; i < n; ++i)
    if (per_camera[i].views.empty())
      throw InputError("--camera " + req.camera_globs[i] + ": matches no image name of the corners files");
  write_corners_vnl(dir.path() + "/corners.vnl", all, "corners for mrcal-calibrate-cameras, written by decal validate");

  const cv::Matx33d& K0 = rig.cameras[0].calibration.camera.K;
  std::vector<std::string> args = {tools.python,         tools.calibrate,
                                   "--corners-cache",    dir.path() + "/corners.vnl",
                                   "--lensmodel",        req.lensmodel,
                                   "--focal",            g17((K0(0, 0) + K0(1, 1)) / 2),
                                   "--object-spacing",   g17(req.board.spacing),
                                   "--object-width-n",   std::to_string(req.board.width),
                                   "--object-height-n",  std::to_string(req.board.height),
                                   "--imagersize",       std::to_string(size.width),
                                   std::to_string(size.height),
                                   "--outdir",           dir.path()};
  if (req.mrcal_flat_board) args.push_back("--skip-calobject-warp-solve");
  for (const std::string& g : req.camera_globs) args.push_back(g);
  const ProcessResult run = run_process(args, dir.path(), tools.timeout_seconds);
  if (run.exit_code != 0) {
    std::string m = last_line(run.err);
    if (m.empty()) m = last_line(run.out);
    throw InputError("mrcal-calibrate-cameras failed (exit " + std::to_string(run.exit_code) + "): " + m);
  }

  verdict.pass = true;
  std::vector<Pose> mrcal_extrinsics;
  for (int i = 0; i < n; ++i) {
    const std::string model = dir.path() + "/camera-" + std::to_string(i) + ".cameramodel";
    const std::string corners = dir.path() + "/camera-" + std::to_string(i) + ".vnl";
    write_corners_vnl(corners, per_camera[i]);
    ValidateOptions o;
    static_cast<MrcalCheckRequest&>(o).board = req.board;
    std::string stem = req.rig_path;
    if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".yaml") == 0) stem.resize(stem.size() - 5);
    o.calib_path = stem + "-cam" + std::to_string(i) + ".yaml";
    o.corners_paths = {corners};
    o.image_size = size;
    o.mrcal_model_path = model;
    o.tolerance_px = req.tolerance_px;
    o.tools = tools;
    const ValidationResult r = run_validation(o);
    verdict.pass = verdict.pass && r.pass;
    verdict.lines.push_back("camera " + std::to_string(i) + " (" + rig.cameras[i].name + "): " + summary_line(r));
    mrcal_extrinsics.push_back(cameramodel_extrinsics(read_whole_file_or_throw(model), model));
  }

  const cv::Matx33d R0 = rotation(rig.cameras[0].cam_from_ref);
  const cv::Vec3d t0 = rig.cameras[0].cam_from_ref.tvec;
  for (int i = 1; i < n; ++i) {
    // decal's cam_i_from_cam_0 against mrcal's rt_cam_ref (camera 0 = mrcal's reference).
    const cv::Matx33d Rd = rotation(rig.cameras[i].cam_from_ref) * R0.t();
    const cv::Vec3d td = rig.cameras[i].cam_from_ref.tvec - Rd * t0;
    const cv::Matx33d Rm = rotation(mrcal_extrinsics[i]);
    const cv::Vec3d tm = mrcal_extrinsics[i].tvec;
    cv::Vec3d dr;
    cv::Rodrigues(Rd * Rm.t(), dr);
    const double rot_deg = cv::norm(dr) * 180 / M_PI;
    const double trans = cv::norm(td - tm);
    if (!std::isfinite(rot_deg) || !std::isfinite(trans))
      throw NumericalError("decal validate --rig: extrinsic of camera " + std::to_string(i) + " is not finite");
    const bool ok = rot_deg <= req.max_rotation_deg && trans <= req.max_translation;
    verdict.pass = verdict.pass && ok;
    const std::string& unit = req.board.unit;
    verdict.lines.push_back("extrinsic camera 0 -> " + std::to_string(i) + ": " + (ok ? "PASS" : "FAIL") +
                            "  rotation diff " + fixed(rot_deg, 4) + " deg (max " + fixed(req.max_rotation_deg, 4) +
                            "), translation diff " + fixed(trans, 3) + " " + unit + " (max " +
                            fixed(req.max_translation, 3) + "); baseline decal " + fixed(cv::norm(td), 3) +
                            " mrcal " + fixed(cv::norm(tm), 3) + " " + unit);
  }
}

}  // namespace
}  // namespace decal::validate

extern "C" void decal_validate_rig_entry(const decal::MrcalRigCheckRequest* request,
                                         decal::MrcalRigCheckVerdict* verdict) {
  decal::validate::MrcalTools tools = decal::validate::mrcal_tools_from_env();
  tools.timeout_seconds = request->mrcal_timeout_seconds;
  decal::validate::run_rig_validation(*request, tools, *verdict);
}

// decal calibrate --camera GLOB|DIR --camera GLOB|DIR ...: a stereo pair or a multi-camera rig
// (core/rig/calibrate_rig.h) -> RIG.yaml (core/rig/rig_yaml.h) and each camera's own YAML.
#include "tool/calibrate_rig.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <glob.h>

#include "core/calibrate/options.h"
#include "core/error.h"
#include "core/imaging/image_set.h"
#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/io/corners_io.h"
#include "core/rig/calibrate_rig.h"
#include "core/rig/epipolar.h"
#include "core/rig/kalibr.h"
#include "core/rig/rig_export.h"
#include "core/rig/rig_frames.h"
#include "core/rig/rig_yaml.h"
#include "tool/args.h"

namespace decal::tool {

const char* const kRigUsage =
    "\n"
    "Rigs (stereo pairs, several cameras): give one --camera per camera (two or more):\n"
    "  decal calibrate --corners FILE [--corners FILE ...] --camera 'left*.jpg' --camera 'right*.jpg'\n"
    "                  --image-size WxH[,WxH...] BOARD -o RIG.yaml\n"
    "                  [--model M[,M...]] [--method decoupled|zhang] [--board-warp|--flat-board]\n"
    "                  [--fix-intrinsics CAM=CAL.yaml ...] [--reference N]\n"
    "                  [--test-corners FILE] [--cross-validate] [--quiet]\n"
    "                  [--cameramodel-dir DIR] [--ros-camera-info-dir DIR] [--kalibr CAMCHAIN.yaml]\n"
    "  decal calibrate --camera DIR|'left/*.png' --camera DIR|'right/*.png' BOARD -o RIG.yaml ...\n"
    "--camera GLOB with --corners: the camera's images are the corner files' images whose names\n"
    "      match GLOB (fnmatch, as mrcal-calibrate-cameras' globs). Without --corners: an image\n"
    "      folder or a glob of image files, detected as --images does (ChArUco boards included:\n"
    "      partial views pair by corner id). Frames: per camera the names (without folders) are\n"
    "      PREFIX NUMBER SUFFIX with PREFIX and SUFFIX common to the camera; equal numbers in two\n"
    "      cameras are one instant (mrcal's rule: 'left*.jpg' 'right*.jpg' pairs left01/right01).\n"
    "      A frame seen by one camera only still serves that camera's intrinsics. One image\n"
    "      (file or bytes) in two cameras, or twice in one, is an error (exit 2).\n"
    "--image-size WxH for every camera, or W1xH1,W2xH2,... one per camera in --camera order.\n"
    "--model M for every camera, or M1,M2,... per camera (default auto for each).\n"
    "Each camera is first calibrated alone (as for one camera); the extrinsics start from the\n"
    "      frames that cameras share (robust mean of the per-frame relative poses, through the\n"
    "      maximum spanning tree of shared frames); then one least squares over every camera's\n"
    "      intrinsics, the extrinsics and the frames' board poses, with 5-sigma outlier rejection\n"
    "      across cameras. --reference N: camera N (0-based, default 0) is the reference.\n"
    "--fix-intrinsics CAM=CAL.yaml (CAM: index or --camera text): that camera's intrinsics are\n"
    "      loaded from a calibration YAML of its image size and held; only its pose is solved.\n"
    "-o RIG.yaml: every camera (camN: name, image size, camera_matrix, distortion_coefficients,\n"
    "      R, T with X_cam = R X_ref + T in the board's unit, baseline, rms, extrinsics_sigma);\n"
    "      for a pair also OpenCV's stereo keys M1 D1 M2 D2 R T E F R1 R2 P1 P2 Q (stereoRectify\n"
    "      on the OpenCV 8-coefficient equivalents). Next to it RIG-cam0.yaml, RIG-cam1.yaml, ...:\n"
    "      each camera's single-camera YAML with the joint solve's intrinsics and poses.\n"
    "--test-corners FILE: held-out frames (same --camera globs): test_epipolar_rms_px, for each\n"
    "      corner seen by two cameras the angle of the second camera's ray to the epipolar plane\n"
    "      of the first's, times the second's fx (px), RMS. --cross-validate: the rigs of the\n"
    "      even and the odd frames (by position), each scored so on the other half, and how far\n"
    "      apart they are (rotation deg, translation).\n"
    "--cameramodel-dir DIR: DIR/camera-N.cameramodel, mrcal's, with extrinsics rt_cam_ref (the\n"
    "      reference camera at the identity; translation in the board's unit).\n"
    "--ros-camera-info-dir DIR: DIR/camera-N.yaml, ROS camera_info; cameras 0 and 1 with the pair's\n"
    "      rectification R and projection P (cv::stereoRectify; the right one's P[0][3] = -fx' B, B in m).\n"
    "--kalibr FILE: Kalibr camchain.yaml (cam0, cam1, ...; T_cn_cnm1 in metres). Exact for\n"
    "      kannala-brandt (pinhole-equidistant), double-sphere (ds), eucm and opencv8 with k3..k6 = 0\n"
    "      (pinhole-radtan); any other model is written as its best pinhole-radtan or -equidistant\n"
    "      fit with a warning giving the fit's RMS and max px, and refused (exit 2) when that max\n"
    "      exceeds 1 px.\n"
    "Exit 2 (one line naming the camera, frame or file): a glob matching no image, an image\n"
    "      under two globs, names without a frame number, numbers that pair no images, a camera\n"
    "      with fewer than 3 views or sharing no frame with the others, a fixed calibration of\n"
    "      another image size.\n";

bool wants_rig(const std::vector<std::string>& argv) {
  return std::find(argv.begin(), argv.end(), "--camera") != argv.end();
}

namespace {

// "a,b,c" -> {a, b, c}; one value -> n copies.
std::vector<std::string> per_camera(const std::string& text, size_t n, const std::string& flag) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (parts.size() == 1) return std::vector<std::string>(n, parts[0]);
  if (parts.size() != n)
    throw InputError(flag + " " + quote_input(text) + ": " + std::to_string(parts.size()) + " values for " +
                     std::to_string(n) + " cameras (give one, or one per --camera)");
  return parts;
}

// Files of one camera given without --corners: a folder's images, or a glob on disk.
std::vector<std::string> camera_files(const std::string& spec) {
  if (std::filesystem::is_directory(spec)) return expand_image_paths({spec});
  glob_t g{};
  const int rc = ::glob(spec.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) files.push_back(g.gl_pathv[i]);
  globfree(&g);
  if (files.empty()) throw InputError("--camera " + quote_input(spec) + ": matches no image file (and is not a folder)");
  return files;
}

// A corner off camera c's imager means the wrong --image-size for it.
void check_on_imager(const Observations& obs, cv::Size size, const std::string& camera) {
  for (const auto& v : obs.views)
    for (size_t j = 0; j < v.points.size(); ++j) {
      if (!(v.weights[j] > 0)) continue;
      const cv::Point2d& p = v.points[j];
      if (p.x < -0.5 - kImageMarginPx || p.y < -0.5 - kImageMarginPx || p.x > size.width - 0.5 + kImageMarginPx ||
          p.y > size.height - 0.5 + kImageMarginPx)
        throw InputError("camera " + camera + ": image '" + v.name + "': a corner at (" + std::to_string(p.x) + ", " +
                         std::to_string(p.y) + ") is off its " + std::to_string(size.width) + "x" +
                         std::to_string(size.height) + " imager (--image-size)");
    }
}

std::string sibling(const std::string& out, int c) {
  std::string stem = out;
  if (stem.size() > 5 && (stem.substr(stem.size() - 5) == ".yaml" || stem.substr(stem.size() - 4) == ".yml"))
    stem = stem.substr(0, stem.rfind('.'));
  return stem + "-cam" + std::to_string(c) + ".yaml";
}

}  // namespace

int run_rig(const std::vector<std::string>& argv) {
  auto flags = board_flag_specs();
  flags.push_back({"corners", 1, true});
  flags.push_back({"camera", 1, true});
  flags.push_back({"fix-intrinsics", 1, true});
  for (const char* f : {"image-size", "o", "method", "model", "reference", "test-corners", "cameramodel-dir",
                        "ros-camera-info-dir", "kalibr"})
    flags.push_back({f});
  for (const char* f : {"cross-validate", "board-warp", "flat-board", "quiet"}) flags.push_back({f, 0});
  const Args a("calibrate", argv, flags);
  a.require("o");
  const std::vector<std::string> specs = a.all("camera");
  const size_t nc = specs.size();
  if (nc < 2) throw InputError("--camera: a rig needs two or more (one --camera per camera)");
  const bool from_corners = a.has("corners");
  if (from_corners) a.require("image-size");
  const Board board = board_from_args(a);
  const bool quiet = a.has("quiet");

  // Per-camera options.
  const std::vector<std::string> models = per_camera(a.get_or("model", a.has("method") ? "" : kAutoModel), nc, "--model");
  RigCalibrateOptions ro;
  for (size_t c = 0; c < nc; ++c) {
    CalibrateOptions opt;
    opt.method = a.get_or("method", opt.method);
    opt.model = models[c];
    if (is_auto_model(opt) && a.has("method"))
      throw InputError("--model auto chooses the method too: give --model auto or --method, not both");
    opt.board_warp = a.has("board-warp");
    if (opt.board_warp && a.has("flat-board")) throw InputError("give --board-warp or --flat-board, not both");
    opt.select_board_warp = is_auto_model(opt) && !opt.board_warp && !a.has("flat-board");
    validate_options(opt);
    ro.cameras.push_back(opt);
  }
  if (a.has("reference")) {
    ro.reference = static_cast<int>(a.get_int("reference"));
    if (ro.reference < 0 || ro.reference >= static_cast<int>(nc))
      throw InputError("--reference " + a.get("reference") + ": the cameras are 0.." + std::to_string(nc - 1));
  }
  std::vector<cv::Size> sizes;
  if (a.has("image-size"))
    for (const auto& s : per_camera(a.get("image-size"), nc, "--image-size")) {
      const auto [w, h] = parse_size(s, "--image-size");
      sizes.emplace_back(w, h);
    }

  // --fix-intrinsics CAM=FILE
  ro.fixed.resize(nc);
  std::vector<std::string> fixed_files;
  for (const auto& spec : a.all("fix-intrinsics")) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw InputError("--fix-intrinsics " + quote_input(spec) + ": expected CAM=CAL.yaml");
    const std::string cam = spec.substr(0, eq), file = spec.substr(eq + 1);
    int index = -1;
    for (size_t c = 0; c < nc; ++c)
      if (specs[c] == cam) index = static_cast<int>(c);
    if (index < 0 && std::all_of(cam.begin(), cam.end(), ::isdigit) && cam.size() < 6) index = std::stoi(cam);
    if (index < 0 || index >= static_cast<int>(nc))
      throw InputError("--fix-intrinsics " + quote_input(spec) + ": no camera " + quote_input(cam) +
                       " (an index 0.." + std::to_string(nc - 1) + " or a --camera text)");
    if (ro.fixed[index]) throw InputError("--fix-intrinsics: camera " + cam + " given twice");
    fixed_files.push_back(file);
    ro.fixed[index] = read_calibration_yaml(file);
  }

  const std::string out = a.get("o");
  OutputTransaction outputs;
  for (const auto& f : a.all("corners")) outputs.input(f, "--corners");
  for (const auto& f : fixed_files) outputs.input(f, "--fix-intrinsics");
  if (a.has("test-corners")) outputs.input(a.get("test-corners"), "--test-corners");
  if (a.has("object-points")) outputs.input(a.get("object-points"), "--object-points");
  outputs.output(out, "-o");
  for (size_t c = 0; c < nc; ++c) outputs.output(sibling(out, static_cast<int>(c)), "-o (camera " + std::to_string(c) + ")");
  if (!from_corners)
    for (const auto& spec : specs)
      for (const auto& f : camera_files(spec)) outputs.input(f, "--camera " + spec);
  const std::pair<const char*, const char*> dirs[] = {{"cameramodel-dir", ".cameramodel"},
                                                      {"ros-camera-info-dir", ".yaml"}};
  for (const auto& [flag, ext] : dirs)
    if (a.has(flag)) {
      outputs.folder(a.get(flag), std::string("--") + flag);
      for (const auto& f : rig_camera_files(a.get(flag), nc, ext)) outputs.output(f, std::string("--") + flag);
    }
  if (a.has("kalibr")) outputs.output(a.get("kalibr"), "--kalibr");
  outputs.check();
  for (const auto& dir : dirs)
    if (a.has(dir.first)) {
      std::error_code ec;
      std::filesystem::create_directories(a.get(dir.first), ec);
      if (ec) throw InputError(a.get(dir.first), 0, "cannot create the directory: " + ec.message());
    }

  const int min_corners = ro.cameras[0].method == "decoupled" ? kMinCornersProjective : kMinCornersHomography;
  std::vector<Observations> cams;
  if (from_corners) {
    CornersReadOptions opt;
    opt.warn_skipped = !quiet;
    opt.min_corners_per_view = min_corners;
    const Observations all = read_corners_files(a.all("corners"), board.width, board.height, opt);
    cams = split_by_globs(all, specs);
  } else {
    std::vector<cv::Size> found;
    DistinctFiles distinct("image");  // across the cameras too: one image is one camera's view
    for (size_t c = 0; c < nc; ++c) {
      const ImageSet set = detect_image_set(camera_files(specs[c]), board, quiet, &distinct);
      cams.push_back(set.observations);
      found.push_back(set.size);
    }
    if (!sizes.empty()) {
      for (size_t c = 0; c < nc; ++c)
        if (sizes[c] != found[c])
          throw InputError("--image-size: camera " + specs[c] + ": its images are " + std::to_string(found[c].width) + "x" +
                           std::to_string(found[c].height));
    }
    sizes = found;
  }
  for (size_t c = 0; c < nc; ++c) check_on_imager(cams[c], sizes[c], specs[c]);
  ro.image_sizes = sizes;
  const RigViews rv = assign_frames(specs, cams);

  Rig rig = calibrate_rig(board, rv, ro);
  std::string worst_test_frame;
  // The single-camera solves' warnings, except about their projection uncertainty: the rig
  // does not report that figure (the joint solve moved the intrinsics).
  if (!quiet)
    for (const auto& cam : rig.cameras)
      for (const auto& w : cam.calibration.warnings)
        if (w.rfind("no projection uncertainty", 0) != 0)
          std::fprintf(stderr, "decal: warning: camera %s: %s\n", cam.name.c_str(), w.c_str());
  if (a.has("test-corners")) {
    CornersReadOptions topt;
    topt.warn_skipped = !quiet;
    topt.min_views = 1;
    const Observations test = read_corners_vnl(a.get("test-corners"), board.width, board.height, topt);
    const RigViews tv = assign_frames(specs, split_by_globs(test, specs));
    const EpipolarError e = epipolar_error(rig, tv);
    rig.test_epipolar_rms_px = e.rms_px;
    const auto worst = std::max_element(e.frame_rms_px.begin(), e.frame_rms_px.end());
    worst_test_frame = tv.frame_ids[worst - e.frame_rms_px.begin()] + " (" + std::to_string(*worst).substr(0, 6) + " px)";
  }
  if (a.has("cross-validate")) rig.cross_validation = cross_validate_rig(board, rv, ro);

  write_rig_yaml(out, rig);
  for (size_t c = 0; c < nc; ++c) write_calibration_yaml(sibling(out, static_cast<int>(c)), rig.cameras[c].calibration);
  if (a.has("cameramodel-dir")) write_rig_cameramodels(a.get("cameramodel-dir"), rig, rv.cameras);
  if (a.has("ros-camera-info-dir")) write_rig_ros_camera_info(a.get("ros-camera-info-dir"), rig);
  if (a.has("kalibr"))
    for (const auto& w : write_kalibr_camchain(a.get("kalibr"), rig, rv.cameras))
      if (!quiet) std::fprintf(stderr, "decal: warning: %s\n", w.c_str());
  outputs.commit();

  if (!quiet) {
    const std::string unit = board.unit;
    std::printf("%s: %zu cameras, %zu frames, reference cam%d, RMS %.4f px (%d iterations)\n", out.c_str(), nc,
                rig.frame_ids.size(), rig.reference, rig.rms, rig.iterations);
    for (size_t c = 0; c < nc; ++c) {
      const RigCamera& cam = rig.cameras[c];
      const Calibration& cal = cam.calibration;
      std::printf("cam%zu %s: %s %s, %zu views, RMS %.4f px, %d outliers, fx %.3f fy %.3f cx %.3f cy %.3f%s\n", c,
                  cam.name.c_str(), cal.method.c_str(), cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none",
                  cam.frames.size(), cam.rms, cam.outliers, cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2), cal.camera.K(1, 2),
                  cam.intrinsics_fixed ? " (fixed)" : "");
      if (static_cast<int>(c) != rig.reference) {
        const cv::Vec3d& t = cam.cam_from_ref.tvec;
        std::printf("  from cam%d: baseline %.4f %s, T (%.4f, %.4f, %.4f), rotation %.4f deg", rig.reference,
                    rig.baseline(static_cast<int>(c)), unit.c_str(), t[0], t[1], t[2], cv::norm(cam.cam_from_ref.rvec) * 180 / M_PI);
        if (cam.extrinsics_sigma)
          std::printf(" (1-sigma %.4f deg, %.4f %s)", (*cam.extrinsics_sigma)[0], (*cam.extrinsics_sigma)[1], unit.c_str());
        std::printf("\n");
      }
    }
    std::vector<int> order(rig.frame_rms.size());
    for (size_t f = 0; f < order.size(); ++f) order[f] = static_cast<int>(f);
    std::sort(order.begin(), order.end(), [&](int x, int y) { return rig.frame_rms[x] > rig.frame_rms[y]; });
    std::printf("worst frames:");
    for (size_t k = 0; k < std::min<size_t>(3, order.size()); ++k)
      std::printf(" %s (%.4f px)", rig.frame_ids[order[k]].c_str(), rig.frame_rms[order[k]]);
    std::printf("\n");
    if (rig.test_epipolar_rms_px)
      std::printf("held-out epipolar RMS %.4f px, worst test frame %s\n", *rig.test_epipolar_rms_px, worst_test_frame.c_str());
    if (const auto& x = rig.cross_validation)
      std::printf("cross-validation: epipolar RMS even->odd %.4f px, odd->even %.4f px; halves differ by %.4f deg, %.4f %s\n",
                  x->even_on_odd_epipolar_px, x->odd_on_even_epipolar_px, x->rotation_deg, x->translation, unit.c_str());
  }
  return kExitOk;
}

}  // namespace decal::tool

#include "tool/undistort_rig.h"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <map>
#include <set>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/imaging/image_io.h"
#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/rig/rectify.h"
#include "core/rig/rig_yaml_read.h"
#include "tool/args.h"

namespace decal::tool {

const char* kUndistortRigUsage =
    "       decal undistort --rig RIG.yaml --rectify [--pair A,B] [--rectification auto|pinhole|latlon]\n"
    "                       [--alpha A] [--out-dir DIR] [--maps MAPS.yaml] [--corners CORNERS.vnl]...\n"
    "                       [--quiet] [IMAGE_A IMAGE_B]...\n"
    "\n"
    "With --rig: rectifies the pair of cameras A, B (default 0,1: cam0 and cam1 of RIG.yaml, as\n"
    "'decal calibrate' writes it for several cameras) so that epipolar lines are image rows.\n"
    "  --rectification pinhole: cv::stereoRectify (cv::fisheye::stereoRectify when both cameras are\n"
    "      kannala-brandt: balance A) with free scaling --alpha A (default 0: only valid pixels);\n"
    "      latlon: azimuth/elevation about the baseline (as mrcal-stereo's LENSMODEL_LATLON), for\n"
    "      fisheyes; auto (default): pinhole unless the images' borders reach 70 degrees off the\n"
    "      rectified axis.\n"
    "  IMAGE_A IMAGE_B: pairs of images (A's first); each rectified image goes to DIR/<its file name>.\n"
    "  --maps MAPS.yaml: writes rectification, image_width, image_height, baseline, and for N = A, B\n"
    "      camN_R (camera -> rectified frame), camN_P and Q (pinhole) or latlon_f, latlon_az0,\n"
    "      latlon_el0 (latlon: pixel (u, v) = f (azimuth - az0, elevation - el0), radians), and\n"
    "      camN_map1, camN_map2 (CV_32FC1): cv::remap(src, dst, map1, map2, INTER_LINEAR)\n"
    "      rectifies camera N's image; -1 where no ray projects.\n"
    "  --corners CORNERS.vnl: corners of both cameras' images; a view belongs to the camera whose\n"
    "      name (a glob) it matches, or, with two files and no glob matching, to A then B; views\n"
    "      of one frame share the last number in their names. Prints the vertical disparity of the\n"
    "      corners seen by both after rectification (RMS, max px).\n"
    "Every output is written only once all are complete (exit 2 on bad input: nothing written).\n";

namespace {

namespace fs = std::filesystem;

// The last run of digits of a file name (mrcal's frame number), as an integer; -1 when none.
long frame_number(const std::string& name) {
  const std::string base = fs::path(name).filename().string();
  size_t end = base.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(base[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(base[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return -1;
  return std::stol(base.substr(begin, end - begin));
}

bool is_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// The views of camera A and B at each frame both see.
struct CornerPairs {
  std::vector<Observations> sets;  // what was read, kept alive for the pointers
  std::vector<std::pair<const View*, const View*>> frames;
};

CornerPairs pair_corners(const std::vector<std::string>& files, const RigCamera& a, const RigCamera& b) {
  CornerPairs out;
  const Calibration& ca = a.calibration;
  if (ca.board_width <= 0 || ca.board_height <= 0)
    throw InputError("--corners: the rig file gives no board_width, board_height to read them with");
  CornersReadOptions opt;
  opt.min_views = 1;
  for (const auto& f : files) out.sets.push_back(read_corners_vnl(f, ca.board_width, ca.board_height, opt));
  std::map<long, const View*> of_a, of_b;
  for (size_t s = 0; s < out.sets.size(); ++s)
    for (const View& v : out.sets[s].views) {
      const std::string base = fs::path(v.name).filename().string();
      bool in_a = is_glob(a.name) && fnmatch(fs::path(a.name).filename().c_str(), base.c_str(), 0) == 0;
      bool in_b = is_glob(b.name) && fnmatch(fs::path(b.name).filename().c_str(), base.c_str(), 0) == 0;
      if (!in_a && !in_b && out.sets.size() == 2) (s == 0 ? in_a : in_b) = true;
      if (!in_a && !in_b) continue;
      if (in_a && in_b)
        throw InputError(files[s], 0, "view '" + v.name + "' matches both cameras' names");
      const long n = frame_number(v.name);
      if (n < 0) throw InputError(files[s], 0, "view '" + v.name + "' has no frame number in its name");
      auto& m = in_a ? of_a : of_b;
      if (!m.emplace(n, &v).second)
        throw InputError(files[s], 0, "two views of camera '" + (in_a ? a.name : b.name) + "' at frame " + std::to_string(n));
    }
  for (const auto& [n, va] : of_a)
    if (const auto it = of_b.find(n); it != of_b.end()) out.frames.emplace_back(va, it->second);
  if (out.frames.empty())
    throw InputError("--corners: no frame is seen by both cameras '" + a.name + "' and '" + b.name + "'");
  return out;
}

std::string format_maps(const Rectification& r, int ia, int ib, const UndistortMaps maps[2]) {
  cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  cv::write(out, "rectification", to_string(r.kind));
  out << "image_width" << r.size.width << "image_height" << r.size.height;
  out << "baseline" << r.baseline;
  const int idx[2] = {ia, ib};
  for (int k = 0; k < 2; ++k) out << "cam" + std::to_string(idx[k]) + "_R" << cv::Mat(r.R[k]);
  if (r.kind == RectificationKind::Pinhole) {
    for (int k = 0; k < 2; ++k) out << "cam" + std::to_string(idx[k]) + "_P" << cv::Mat(r.P[k]);
    out << "Q" << cv::Mat(r.Q);
  } else {
    out << "latlon_f" << r.f << "latlon_az0" << r.az0 << "latlon_el0" << r.el0;
  }
  for (int k = 0; k < 2; ++k) {
    const std::string c = "cam" + std::to_string(idx[k]);
    out << c + "_map1" << maps[k].map1 << c + "_map2" << maps[k].map2;
  }
  return out.releaseAndGetString();
}

}  // namespace

int run_undistort_rig(const std::vector<std::string>& argv) {
  const Args a("undistort", argv,
               {{"rig"}, {"rectify", 0}, {"pair"}, {"rectification"}, {"alpha"}, {"out-dir"}, {"maps"},
                {"corners", 1, true}, {"quiet", 0}},
               /*allow_positionals=*/true);
  if (!a.has("rectify")) throw InputError("decal undistort --rig: give --rectify (see 'decal help undistort')");
  const std::vector<std::string>& images = a.positionals();
  if (images.size() % 2) throw InputError("decal undistort --rig: IMAGE files come in pairs (camera A's, then B's)");
  if (images.empty() && !a.has("maps") && !a.has("corners"))
    throw InputError("decal undistort --rig: give IMAGE pairs, --maps MAPS.yaml or --corners (see 'decal help undistort')");
  if (!images.empty()) a.require("out-dir");
  if (a.has("out-dir") && images.empty()) throw InputError("decal undistort: --out-dir given but no IMAGE");
  if (a.has("maps")) {
    const std::string ext = fs::path(a.get("maps")).extension().string();
    if (ext != ".yaml" && ext != ".yml") throw InputError("--maps: '" + a.get("maps") + "' must end in .yaml or .yml");
  }
  const std::string kind = a.get_or("rectification", "auto");
  if (kind != "auto" && kind != "pinhole" && kind != "latlon")
    throw InputError("--rectification: '" + kind + "' is not auto, pinhole or latlon");
  const double alpha = a.get_double_or("alpha", 0.0);
  if (!(alpha >= 0 && alpha <= 1)) throw InputError("--alpha: must be in [0, 1]");

  OutputTransaction tx;  // everything checked first; all written or none
  tx.input(a.get("rig"), "--rig");
  for (const auto& f : a.all("corners")) tx.input(f, "--corners");
  std::vector<std::string> outputs;
  std::set<std::string> names;
  for (const std::string& in : images) {
    tx.input(in, "IMAGE");
    const fs::path name = fs::path(in).filename();
    if (!names.insert(name.string()).second)
      throw InputError(in, 0, "two inputs named '" + name.string() + "' would both be written to " + a.get("out-dir"));
    outputs.push_back((fs::path(a.get("out-dir")) / name).string());
  }
  if (a.has("out-dir")) tx.folder(a.get("out-dir"), "--out-dir");
  for (const auto& o : outputs) tx.output(o, "--out-dir");
  if (a.has("maps")) tx.output(a.get("maps"), "--maps");
  tx.check();
  if (a.has("out-dir")) {
    std::error_code ec;
    fs::create_directories(a.get("out-dir"), ec);
    if (ec) throw InputError(a.get("out-dir"), 0, "cannot create the directory: " + ec.message());
  }

  std::vector<std::string> warnings;
  const Rig rig = read_rig_yaml(a.get("rig"), &warnings);
  const bool quiet = a.has("quiet");
  if (!quiet)
    for (const auto& w : warnings) std::fprintf(stderr, "decal: warning: %s\n", w.c_str());
  int ia = 0, ib = 1;
  if (a.has("pair")) {
    const std::vector<double> p = parse_list(a.get("pair"), 2, "--pair");
    ia = static_cast<int>(p[0]), ib = static_cast<int>(p[1]);
    const int n = static_cast<int>(rig.cameras.size());
    if (ia != p[0] || ib != p[1] || ia < 0 || ib < 0 || ia >= n || ib >= n || ia == ib)
      throw InputError("--pair: '" + a.get("pair") + "' is not two different camera indices below " + std::to_string(n));
  }
  const RigCamera &A = rig.cameras[ia], &B = rig.cameras[ib];
  const PairTransform t = pair_transform(A.cam_from_ref, B.cam_from_ref);
  const Rectification r = kind == "pinhole" ? rectify_pinhole(A.calibration, B.calibration, t, alpha)
                          : kind == "latlon" ? rectify_latlon(A.calibration, B.calibration, t)
                                             : rectify_auto(A.calibration, B.calibration, t, alpha);
  const UndistortMaps maps[2] = {rectify_maps(A.calibration, r, 0), rectify_maps(B.calibration, r, 1)};

  for (size_t i = 0; i < images.size(); ++i) {
    const Calibration& cal = (i % 2 ? B : A).calibration;
    const cv::Mat img = read_image(images[i], quiet);  // refuses what it cannot read fully
    if (img.cols != cal.camera.image_width || img.rows != cal.camera.image_height)
      throw InputError(images[i], 0, "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                         ", camera '" + (i % 2 ? B : A).name + "' has " + std::to_string(cal.camera.image_width) +
                                         "x" + std::to_string(cal.camera.image_height));
    const std::vector<unsigned char> bytes =
        encode_image(remap_image(img, maps[i % 2]), fs::path(outputs[i]).extension().string(), outputs[i]);
    write_file_atomic(outputs[i], std::string(bytes.begin(), bytes.end()));
  }
  std::optional<VerticalDisparity> vd;
  if (a.has("corners")) {
    const CornerPairs pairs = pair_corners(a.all("corners"), A, B);
    vd = vertical_disparity(A.calibration, B.calibration, r, pairs.frames);
  }
  if (a.has("maps")) write_file_atomic(a.get("maps"), format_maps(r, ia, ib, maps));
  tx.commit();

  if (!quiet) {
    std::printf("rectification %s of cam%d '%s' and cam%d '%s': %dx%d, baseline %.6g %s", to_string(r.kind).c_str(), ia,
                A.name.c_str(), ib, B.name.c_str(), r.size.width, r.size.height, r.baseline,
                A.calibration.length_unit.c_str());
    if (r.kind == RectificationKind::Pinhole)
      std::printf(", f %.4f px, cx %.4f, cy %.4f%s\n", r.P[0](0, 0), r.P[0](0, 2), r.P[0](1, 2),
                  r.opencv_fisheye ? " (cv::fisheye)" : "");
    else
      std::printf(", %.4f px per radian, azimuth from %.4f deg, elevation from %.4f deg\n", r.f, r.az0 * 180 / CV_PI,
                  r.el0 * 180 / CV_PI);
    if (vd)
      std::printf("vertical disparity: RMS %.4f px, max %.4f px over %d corners in %d frames\n", vd->rms_px, vd->max_px,
                  vd->corners, vd->frames);
    if (!images.empty()) std::printf("%zu image pairs -> %s\n", images.size() / 2, a.get("out-dir").c_str());
    if (a.has("maps")) std::printf("maps -> %s\n", a.get("maps").c_str());
  }
  return kExitOk;
}

}  // namespace decal::tool

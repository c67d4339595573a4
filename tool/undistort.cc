// decal undistort: images through a calibration's native model to a pin-hole camera
// (core/imaging/undistort.h), and the cv::remap maps that do it.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/imaging/image_io.h"
#include "core/imaging/undistort.h"
#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/io/maps_io.h"
#include "core/io/output_plan.h"
#include "tool/args.h"
#include "tool/command.h"
#include "tool/undistort_rig.h"

namespace decal::tool {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: decal undistort --calib CAL.yaml [--out-dir DIR] [--maps MAPS.yaml]\n"
    "                       [--alpha A | --fov-deg F] [--quiet] [IMAGE...]\n"
    "\n"
    "Undistorts images through the calibration's native distortion model (not the OpenCV-8\n"
    "fit of the YAML) to a pin-hole camera new_camera_matrix, at the calibration's image size.\n"
    "Each IMAGE must have that size; its undistorted image goes to DIR/<its file name>\n"
    "(same format, channels -- alpha too -- and depth, e.g. 16-bit PNG; DIR is created; an\n"
    "input is never overwritten).\n"
    "  --alpha A (default 0): cv::getOptimalNewCameraMatrix's free scaling; 0 keeps only\n"
    "      valid pixels, 1 keeps every source pixel (black outside it).\n"
    "  --fov-deg F: a pin-hole of horizontal field of view F degrees (0 < F < 180) centred\n"
    "      on the image; for lenses that see 90 degrees or more off axis, where --alpha\n"
    "      has no pin-hole (exit 2 says so).\n"
    "  --maps MAPS.yaml: writes new_camera_matrix, map1, map2 (CV_32FC1, image size) with\n"
    "      cv::FileStorage (.yaml, .yml, .xml or .json; + .gz gzip-compressed, read by\n"
    "      cv::FileStorage as it is) or as binary maps (.bin: a 96-byte little-endian\n"
    "      header, then float32 map1 and map2; docs/formats.md): cv::remap(src, dst, map1,\n"
    "      map2, INTER_LINEAR) gives the undistorted image; map1/map2 at (u, v) is the source\n"
    "      pixel of output pixel (u, v), what 'decal map --distort' gives for the ideal pixel\n"
    "      K new_camera_matrix^-1 (u, v); -1 where the model has no projection.\n"
    "Prints new_camera_matrix and the files written unless --quiet. Exit 2 on bad input\n"
    "(unreadable, truncated or corrupt image, wrong size): the images before it are\n"
    "written, each file whole, and the maps are not.\n"
    "\n";

int run(const std::vector<std::string>& argv) {
  for (const std::string& arg : argv)
    if (arg == "--rig") return run_undistort_rig(argv);
  const Args a("undistort", argv, {{"calib"}, {"out-dir"}, {"maps"}, {"alpha"}, {"fov-deg"}, {"quiet", 0}},
               /*allow_positionals=*/true);
  a.require("calib");
  const std::vector<std::string>& images = a.positionals();
  if (images.empty() && !a.has("maps"))
    throw InputError("decal undistort: give IMAGE files, --maps MAPS.yaml, or both (see 'decal help undistort')");
  if (!images.empty()) a.require("out-dir");
  if (a.has("out-dir") && images.empty()) throw InputError("decal undistort: --out-dir given but no IMAGE");
  if (a.has("alpha") && a.has("fov-deg")) throw InputError("decal undistort: give --alpha or --fov-deg, not both");
  if (a.has("maps")) maps_file_format(a.get("maps"));  // a bad name is refused before any work

  // Outputs: one per input name, never an input itself.
  std::vector<std::string> outputs;
  if (!images.empty()) {
    const fs::path dir = a.get("out-dir");
    std::set<std::string> names;
    for (const std::string& in : images) {
      const fs::path name = fs::path(in).filename();
      if (!names.insert(name.string()).second)
        throw InputError(in, 0, "two inputs named '" + name.string() + "' would both be written to " + dir.string());
      outputs.push_back((dir / name).string());
    }
  }
  // The output plan: every file written, never onto an input, all checked before the work.
  OutputPlan plan;
  plan.input(a.get("calib"), "--calib");
  for (const std::string& in : images) plan.input(in, "IMAGE");
  if (a.has("out-dir")) plan.folder(a.get("out-dir"), "--out-dir");
  for (const std::string& out : outputs) plan.output(out, "--out-dir");
  if (a.has("maps")) plan.output(a.get("maps"), "--maps");
  plan.check();

  const Calibration cal = read_calibration_yaml(a.get("calib"));
  const cv::Size size(cal.camera.image_width, cal.camera.image_height);
  cv::Matx33d new_K;
  if (a.has("fov-deg")) {
    const double fov = a.get_double("fov-deg");
    if (!(fov > 0 && fov < 180)) throw InputError("--fov-deg: must be in (0, 180) degrees");
    new_K = fov_camera_matrix(size, fov);
  } else {
    const double alpha = a.get_double_or("alpha", 0.0);
    if (!(alpha >= 0 && alpha <= 1)) throw InputError("--alpha: must be in [0, 1]");
    const auto K = alpha_camera_matrix(cal, size, alpha);
    if (!K)
      throw InputError(a.get("calib"), 0,
                       "the model does not unproject the whole image border (its valid domain ends inside the image, "
                       "as for lenses that see 90 degrees or more off axis): give --fov-deg F");
    new_K = *K;
  }

  const UndistortMaps maps = undistort_maps(cal, new_K, size);
  // One image at a time (a set of large images need not fit in memory together); the
  // directory is made and the maps written only once an image has been read and checked.
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Mat img = read_image(images[i], a.has("quiet"));  // refuses what it cannot read fully
    if (img.size() != size)
      throw InputError(images[i], 0, "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                         ", the calibration's " + std::to_string(size.width) + "x" +
                                         std::to_string(size.height));
    const std::vector<unsigned char> bytes =
        encode_image(remap_image(img, maps), fs::path(outputs[i]).extension().string(), outputs[i]);
    if (i == 0) {
      std::error_code ec;
      fs::create_directories(a.get("out-dir"), ec);
      if (ec) throw InputError(a.get("out-dir"), 0, "cannot create the directory: " + ec.message());
    }
    write_file_atomic(outputs[i], std::string(bytes.begin(), bytes.end()));
  }
  if (a.has("maps")) write_file_atomic(a.get("maps"), format_maps_file(a.get("maps"), {new_K, maps.map1, maps.map2}));

  if (!a.has("quiet")) {
    std::printf("new_camera_matrix: fx %.4f fy %.4f cx %.4f cy %.4f (%dx%d)\n", new_K(0, 0), new_K(1, 1), new_K(0, 2),
                new_K(1, 2), size.width, size.height);
    if (!images.empty()) std::printf("%zu images -> %s\n", images.size(), a.get("out-dir").c_str());
    if (a.has("maps")) std::printf("maps -> %s\n", a.get("maps").c_str());
  }
  return kExitOk;
}

const bool registered =
    register_command({"undistort", "undistort images to a pin-hole camera, or rectify a rig pair; cv::remap maps",
                      std::string(kUsage) + kUndistortRigUsage, run});

}  // namespace
}  // namespace decal::tool

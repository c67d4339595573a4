#include "core/rig/rig_yaml_read.h"

#include <cmath>
#include <cstring>
#include <filesystem>

#include <opencv2/calib3d.hpp>

#include "core/board.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/io/calibration_yaml.h"
#include "core/io/read_file.h"

namespace decal {
namespace {

// Keys of one map node; every problem names the file and "camN.KEY".
class NodeReader {
 public:
  NodeReader(const std::string& path, const cv::FileNode& node, std::string prefix)
      : path_(path), node_(node), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(path_, 0, "key " + prefix_ + key + ": " + what);
  }
  bool has(const char* key) const { return !node_[key].isNone(); }

  double real(const char* key) const {
    const cv::FileNode n = node_[key];
    if (n.isNone()) fail(key, "missing");
    if (!n.isReal() && !n.isInt()) fail(key, "is not a number");
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(key, "is not finite");
    return v;
  }
  int integer(const char* key) const {
    const double v = real(key);
    if (v != std::floor(v) || std::fabs(v) > 1e9) fail(key, "is not an integer");
    return static_cast<int>(v);
  }
  std::string text(const char* key) const {
    const cv::FileNode n = node_[key];
    if (n.isNone()) fail(key, "missing");
    if (!n.isString()) fail(key, "is not a string");
    return static_cast<std::string>(n);
  }
  // Row-major elements of an !!opencv-matrix of rows x cols (< 0: any), finite.
  std::vector<double> matrix(const char* key, int rows, int cols) const {
    const cv::FileNode n = node_[key];
    if (n.isNone()) fail(key, "missing");
    if (!n.isMap() || !n["rows"].isInt() || !n["cols"].isInt() || !n["dt"].isString() || !n["data"].isSeq())
      fail(key, "is not an !!opencv-matrix");
    const int r = n["rows"], c = n["cols"];
    // before cv::read, which allocates rows x cols first
    if (r < 0 || c < 0 || static_cast<long long>(r) * c != static_cast<long long>(n["data"].size()))
      fail(key, "declares " + std::to_string(r) + "x" + std::to_string(c) + " but holds " +
                    std::to_string(n["data"].size()) + " numbers");
    if ((rows >= 0 && r != rows) || (cols >= 0 && c != cols))
      fail(key, "is " + std::to_string(r) + "x" + std::to_string(c) + ", expected " +
                    (rows >= 0 ? std::to_string(rows) : std::string("N")) + "x" +
                    (cols >= 0 ? std::to_string(cols) : std::string("N")));
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      fail(key, "is not a readable !!opencv-matrix");
    }
    if (m.channels() != 1) fail(key, "has more than one channel");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    std::vector<double> v(d.begin<double>(), d.end<double>());
    for (double x : v)
      if (!std::isfinite(x)) fail(key, "has a non-finite element");
    return v;
  }

 private:
  const std::string& path_;
  cv::FileNode node_;
  std::string prefix_;
};

// The native model of camera `cal` from its own calibration YAML `sibling` when that holds
// `model` with the same image size and camera_matrix (to 1e-9 relative).
bool native_from_sibling(Calibration& cal, const std::string& model, const std::string& sibling) {
  if (sibling.empty() || !std::filesystem::exists(sibling)) return false;
  try {
    const Calibration own = read_calibration_yaml(sibling);
    if (!own.camera.distortion || own.camera.distortion->name() != model || own.camera.image_width != cal.camera.image_width ||
        own.camera.image_height != cal.camera.image_height || cv::norm(own.camera.K - cal.camera.K) > 1e-9 * cal.camera.K(0, 0))
      return false;
    cal.camera.distortion = std::shared_ptr<DistortionModel>(own.camera.distortion->clone());
    return true;
  } catch (const InputError&) {
    return false;
  }
}

RigCamera read_camera(const std::string& path, const cv::FileNode& node, const std::string& key,
                      const std::string& unit, const std::string& sibling, std::vector<std::string>* warnings) {
  if (!node.isMap()) throw InputError(path, 0, "key " + key + ": missing or not a map");
  const NodeReader y(path, node, key + ".");
  RigCamera cam;
  cam.name = y.has("name") ? y.text("name") : key;
  Calibration& cal = cam.calibration;
  cal.length_unit = unit;
  cal.camera.image_width = y.integer("image_width");
  cal.camera.image_height = y.integer("image_height");
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0) y.fail("image_width", "image size must be positive");
  const std::vector<double> K = y.matrix("camera_matrix", 3, 3);
  cal.camera.K = cv::Matx33d(K.data());
  if (!(cal.camera.K(0, 0) > 0 && cal.camera.K(1, 1) > 0) || cal.camera.K(1, 0) != 0 || cal.camera.K(2, 0) != 0 || cal.camera.K(2, 1) != 0 || cal.camera.K(2, 2) != 1)
    y.fail("camera_matrix", "is not [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  std::vector<double> d = y.matrix("distortion_coefficients", -1, -1);
  if (d.size() != 4 && d.size() != 5 && d.size() != 8)
    y.fail("distortion_coefficients", "has " + std::to_string(d.size()) + " elements, expected 4, 5 or 8");
  d.resize(8, 0.0);
  cal.opencv8 = d;
  const std::string model = y.has("distortion_model") ? y.text("distortion_model") : "opencv8";
  try {
    if (y.has("distortion_params")) {
      const std::vector<double> p = y.matrix("distortion_params", 1, -1);
      const std::string domain = y.has("distortion_domain") ? y.text("distortion_domain") : "normalized";
      cv::Point2d centre;
      if (y.has("distortion_center")) {
        const std::vector<double> c = y.matrix("distortion_center", 1, 2);
        centre = {c[0], c[1]};
      }
      cal.camera.distortion = make_distortion_model(model, p, domain_from_string(domain), centre);
    } else if (model != "none") {
      cal.camera.distortion = make_distortion_model("opencv8", cal.opencv8);
      if (model != "opencv8" && !native_from_sibling(cal, model, sibling) && warnings)
        warnings->push_back(path + ": " + key + " has no distortion_params (nor " +
                            (sibling.empty() ? std::string("a camera YAML beside it") : sibling) +
                            " with its camera_matrix): its " + model +
                            " model is read as its OpenCV-8 fit (distortion_coefficients)");
    }
  } catch (const InputError& e) {
    y.fail("distortion_model", e.what());
  }
  const std::vector<double> R = y.matrix("R", 3, 3), T = y.matrix("T", 3, 1);
  const cv::Matx33d Rm(R.data());
  if (cv::norm(Rm * Rm.t() - cv::Matx33d::eye()) > 1e-6 || cv::determinant(Rm) < 0)
    y.fail("R", "is not a rotation matrix");
  cv::Rodrigues(Rm, cam.cam_from_ref.rvec);
  cam.cam_from_ref.tvec = {T[0], T[1], T[2]};
  return cam;
}

}  // namespace

Rig read_rig_yaml(const std::string& path, std::vector<std::string>* warnings) {
  // RIG.yaml -> RIG-camN.yaml, as decal calibrate names each camera's own YAML
  std::string stem = path;
  for (const char* ext : {".yaml", ".yml"})
    if (stem.size() > std::strlen(ext) && stem.compare(stem.size() - std::strlen(ext), std::string::npos, ext) == 0)
      stem.resize(stem.size() - std::strlen(ext));
  return parse_rig_yaml(read_whole_file_or_throw(path, "cannot open rig file"), path, warnings,
                        [&](int c) { return stem + "-cam" + std::to_string(c) + ".yaml"; });
}

Rig parse_rig_yaml(const std::string& text, const std::string& path, std::vector<std::string>* warnings,
                   const std::function<std::string(int)>& sibling_of) {
  cv::FileStorage fs;
  open_yaml_text(fs, text, path, "rig file");
  if (!fs.root().isMap()) throw InputError(path, 0, "not a YAML/XML map of keys");
  try {
    const NodeReader top(path, fs.root(), "");
    const int n = top.integer("rig_cameras");
    if (n < 2 || n > 64) top.fail("rig_cameras", "must be 2 to 64");
    Rig rig;
    rig.reference = top.has("reference") ? top.integer("reference") : 0;
    if (rig.reference < 0 || rig.reference >= n) top.fail("reference", "is not a camera index below rig_cameras");
    const std::string unit = top.has("length_unit") ? top.text("length_unit") : "mm";
    const int board_width = top.has("board_width") ? top.integer("board_width") : 0;
    const int board_height = top.has("board_height") ? top.integer("board_height") : 0;
    try {
      metres_per_unit(unit);
    } catch (const InputError& e) {
      top.fail("length_unit", e.what());
    }
    for (int c = 0; c < n; ++c) {
      const std::string key = "cam" + std::to_string(c);
      rig.cameras.push_back(read_camera(path, fs[key], key, unit, sibling_of ? sibling_of(c) : "", warnings));
      rig.cameras.back().calibration.board_width = board_width;
      rig.cameras.back().calibration.board_height = board_height;
    }
    const Pose& ref = rig.cameras[rig.reference].cam_from_ref;
    if (cv::norm(ref.rvec) > 1e-9 || cv::norm(ref.tvec) > 1e-9)
      throw InputError(path, 0, "key cam" + std::to_string(rig.reference) + ": the reference camera's R, T are not I, 0");
    return rig;
  } catch (const cv::Exception&) {
    throw InputError(path, 0, "malformed rig file");
  }
}

}  // namespace decal

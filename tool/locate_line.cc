// decal locate-line: one observed ground segment with known endpoints -> the robot's yaw and
// X, Y correction (paper 2 section IV; core/pinhole/line_locate.h). JSON on stdout.
#include <cmath>
#include <cstdio>

#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "core/pinhole/line_locate.h"
#include "tool/args.h"
#include "tool/calibrate_report.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal locate-line --calib CAL.yaml --camera-from-world RX,RY,RZ,TX,TY,TZ\n"
    "                         --world AX,AY BX,BY --pixels AU,AV BU,BV\n"
    "\n"
    "Corrects a ground robot's believed pose from one line segment of known endpoints A, B on\n"
    "the ground plane Z = 0 (Ma-Chen-Moore 2003 section IV, non-iterative line alignment):\n"
    "the two observed (distorted) pixels are undistorted with the calibration's model\n"
    "(analytic for poly-r-r2), intersected with the ground using the believed pose, and the\n"
    "planar motion (rotation about world Z, translation in X, Y) mapping them onto A, B is the\n"
    "correction.\n"
    "  --camera-from-world: believed pose, OpenCV rvec,tvec (world -> camera, the YAML's\n"
    "      extrinsics convention), world units as --world.\n"
    "Output (JSON): yaw_correction_deg (true heading = believed + this), x_correction,\n"
    "y_correction (true - believed camera centre on the ground), corrected_camera_from_world\n"
    "(rvec, tvec), ground_transform {yaw_deg, tx, ty} (world_from_camera_true = G *\n"
    "world_from_camera_believed), mapped_a, mapped_b (the pixels' ground points with the\n"
    "believed pose).\n"
    "Exit 2 on malformed numbers, a zero-length segment or when stdout cannot be written, 3\n"
    "when a ray does not meet the ground in front of the camera.\n";

cv::Point2d pair_of(const std::string& text, const std::string& what) {
  const auto v = parse_list(text, 2, what);
  return {v[0], v[1]};
}

std::string point_json(const cv::Point2d& p) { return "[" + json_number(p.x) + ", " + json_number(p.y) + "]"; }

int run(const std::vector<std::string>& argv) {
  const Args a("locate-line", argv, {{"calib"}, {"camera-from-world"}, {"world", 2}, {"pixels", 2}});
  for (const char* f : {"calib", "camera-from-world", "world", "pixels"}) a.require(f);
  const auto pose6 = parse_list(a.get("camera-from-world"), 6, "--camera-from-world");
  LineObservation o;
  o.camera_from_world.rvec = cv::Vec3d(pose6[0], pose6[1], pose6[2]);
  o.camera_from_world.tvec = cv::Vec3d(pose6[3], pose6[4], pose6[5]);
  const auto world = a.all("world"), pixels = a.all("pixels");
  o.world_a = pair_of(world[0], "--world");
  o.world_b = pair_of(world[1], "--world");
  o.pixel_a = pair_of(pixels[0], "--pixels");
  o.pixel_b = pair_of(pixels[1], "--pixels");
  const Calibration cal = read_calibration_yaml(a.get("calib"));
  const LineCorrection r = locate_line(cal, o);
  const Pose& p = r.corrected_camera_from_world;
  const double deg = 180.0 / M_PI;
  std::string out = "{\n";
  out += "  \"yaw_correction_deg\": " + json_number(r.yaw_correction_rad * deg) + ",\n";
  out += "  \"x_correction\": " + json_number(r.camera_shift.x) + ",\n";
  out += "  \"y_correction\": " + json_number(r.camera_shift.y) + ",\n";
  out += "  \"corrected_camera_from_world\": [";
  for (int i = 0; i < 6; ++i) out += (i ? ", " : "") + json_number(i < 3 ? p.rvec[i] : p.tvec[i - 3]);
  out += "],\n";
  out += "  \"ground_transform\": {\"yaw_deg\": " + json_number(r.yaw_correction_rad * deg) +
         ", \"tx\": " + json_number(r.ground_translation.x) + ", \"ty\": " + json_number(r.ground_translation.y) + "},\n";
  out += "  \"mapped_a\": " + point_json(r.mapped_a) + ",\n";
  out += "  \"mapped_b\": " + point_json(r.mapped_b) + "\n}\n";
  write_stdout(out);
  return kExitOk;
}

const bool registered = register_command(
    {"locate-line", "correct a ground robot's pose from one known line segment (JSON)", kUsage, run});

}  // namespace
}  // namespace decal::tool

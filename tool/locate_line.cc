// decal locate-line: one observed ground segment with known endpoints -> the robot's yaw and
// X, Y correction (paper 2 section IV; core/pinhole/line_locate.h). JSON on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "core/pinhole/line_locate.h"
#include "tool/args.h"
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
    "The correction is a planar motion, which keeps lengths: when the pixels' segment on the\n"
    "ground (believed pose) is more than 1.5 times longer or shorter than A-B, the inputs\n"
    "contradict each other (wrong --world unit, pixels of another segment, a wrong camera\n"
    "height or tilt) and nothing is printed.\n"
    "Exit 2 on malformed numbers, a zero-length segment, such a length mismatch or when stdout\n"
    "cannot be written, 3 when a ray does not meet the ground in front of the camera.\n";

// Largest ratio between the world segment's length and that of the pixels' ground segment
// (either way) that is still read as noise or a small height/tilt error rather than
// inputs that do not belong together.
constexpr double kMaxLengthRatio = 1.5;

void check_lengths_agree(const LineObservation& o, const LineCorrection& r) {
  const double world = cv::norm(o.world_b - o.world_a), mapped = cv::norm(r.mapped_b - r.mapped_a);
  const double ratio = std::max(world / mapped, mapped / world);
  if (ratio <= kMaxLengthRatio) return;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "--world: the segment A-B is %.6g long, but its --pixels meet the ground %.6g apart with the "
                "believed pose (%.3gx; a planar correction keeps lengths, at most %.1fx is accepted): wrong "
                "--world unit, pixels or camera pose?",
                world, mapped, ratio, kMaxLengthRatio);
  throw InputError(buf);
}

cv::Point2d pair_of(const std::string& text, const std::string& what) {
  const auto v = parse_list(text, 2, what);
  return {v[0], v[1]};
}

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
  check_lengths_agree(o, r);
  const Pose& p = r.corrected_camera_from_world;
  const double deg = 180.0 / M_PI;
  nlohmann::ordered_json j;
  j["yaw_correction_deg"] = r.yaw_correction_rad * deg;
  j["x_correction"] = r.camera_shift.x;
  j["y_correction"] = r.camera_shift.y;
  j["corrected_camera_from_world"] = {p.rvec[0], p.rvec[1], p.rvec[2], p.tvec[0], p.tvec[1], p.tvec[2]};
  j["ground_transform"] = {{"yaw_deg", r.yaw_correction_rad * deg},
                           {"tx", r.ground_translation.x},
                           {"ty", r.ground_translation.y}};
  j["mapped_a"] = {r.mapped_a.x, r.mapped_a.y};
  j["mapped_b"] = {r.mapped_b.x, r.mapped_b.y};
  write_stdout(j.dump(2) + "\n");
  return kExitOk;
}

const bool registered = register_command(
    {"locate-line", "correct a ground robot's pose from one known line segment (JSON)", kUsage, run});

}  // namespace
}  // namespace decal::tool

#include "core/rig/kalibr.h"

#include <cstdio>

#include "core/board.h"
#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/ros_camera_info.h"
#include "core/rig/rectify.h"

namespace decal {
namespace {

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml11_number(v[i]);
  return s + "]";
}

std::string g4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string fit_text(const RigCamera& cam, const KalibrCamera& k) {
  return "camera '" + cam.name + "': " + k.why_fitted + ": written as the best fit " + k.camera_model + "-" +
         k.distortion_model + ", RMS " + g4(k.fit_rms_px) + " px, max " + g4(k.fit_max_px) + " px over " +
         std::to_string(k.fit_samples) + " samples of the observed region";
}

}  // namespace

std::vector<KalibrCamera> kalibr_cameras(const Rig& rig, const std::vector<Observations>& obs) {
  if (obs.size() != rig.cameras.size())
    throw InputError("Kalibr export: " + std::to_string(obs.size()) + " corner sets for " +
                     std::to_string(rig.cameras.size()) + " cameras");
  std::vector<KalibrCamera> out;
  for (size_t i = 0; i < rig.cameras.size(); ++i) out.push_back(kalibr_camera(rig.cameras[i].calibration, obs[i]));
  return out;
}

std::string format_kalibr_camchain(const Rig& rig, const std::vector<KalibrCamera>& cams,
                                   std::vector<std::string>* warnings) {
  if (rig.cameras.empty() || cams.size() != rig.cameras.size())
    throw InputError("Kalibr export: " + std::to_string(cams.size()) + " models for " +
                     std::to_string(rig.cameras.size()) + " cameras");
  const std::string& unit = rig.cameras[rig.reference].calibration.length_unit;
  const double to_metres = metres_per_unit(unit);
  std::string s = "# Kalibr camchain written by decal " DECAL_VERSION "; T_cn_cnm1 takes cam(n-1) coordinates to camn's, "
                  "metres (the rig's " + unit + " x " + yaml11_number(to_metres) + ")\n";
  for (size_t i = 0; i < cams.size(); ++i) {
    const RigCamera& rc = rig.cameras[i];
    const KalibrCamera& k = cams[i];
    const std::string cam = "cam" + std::to_string(i);
    s += cam + ":\n";
    s += "  # decal camera '" + rc.name + "', native model " +
         (rc.calibration.camera.distortion ? rc.calibration.camera.distortion->name() : std::string("none")) + "\n";
    if (k.exact) {
      s += "  # exact: the same projection as decal's\n";
    } else {
      s += "  # not exact: " + fit_text(rc, k) + "\n";
      if (warnings) warnings->push_back("Kalibr camchain: " + fit_text(rc, k));
    }
    if (i > 0) {
      const PairTransform t = pair_transform(rig.cameras[i - 1].cam_from_ref, rc.cam_from_ref);
      s += "  T_cn_cnm1:\n";
      for (int r = 0; r < 3; ++r)
        s += "  - " + list({t.R(r, 0), t.R(r, 1), t.R(r, 2), t.T[r] * to_metres}) + "\n";
      s += "  - [0.0, 0.0, 0.0, 1.0]\n";
    }
    s += "  camera_model: " + k.camera_model + "\n";
    s += "  intrinsics: " + list(k.intrinsics) + "\n";
    s += "  distortion_model: " + k.distortion_model + "\n";
    s += "  distortion_coeffs: " + list(k.distortion_coeffs) + "\n";
    s += "  resolution: [" + std::to_string(rc.calibration.camera.image_width) + ", " +
         std::to_string(rc.calibration.camera.image_height) + "]\n";
    s += "  rostopic: /" + cam + "/image_raw\n";
  }
  return s;
}

std::vector<std::string> write_kalibr_camchain(const std::string& path, const Rig& rig,
                                               const std::vector<Observations>& obs,
                                               const KalibrExportOptions& options) {
  const std::vector<KalibrCamera> cams = kalibr_cameras(rig, obs);
  for (size_t i = 0; i < cams.size(); ++i)
    if (!cams[i].exact && !(cams[i].fit_max_px <= options.max_fit_px))
      throw InputError(path + ": Kalibr camchain refused: " + fit_text(rig.cameras[i], cams[i]) +
                       ", beyond " + g4(options.max_fit_px) + " px (calibrated with --method zhang --model "
                       "kannala-brandt, double-sphere or eucm its export is exact)");
  std::vector<std::string> warnings;
  write_file_atomic(path, format_kalibr_camchain(rig, cams, &warnings));
  return warnings;
}

}  // namespace decal

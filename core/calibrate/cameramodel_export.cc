#include "core/calibrate/cameramodel_export.h"

#include <cstdio>

#include "core/calibrate/splined_fit.h"
#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/cameramodel_io.h"

namespace decal {
namespace {

std::string g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// What the file holds of the fit.
SplinedLens splined_lens(const SplinedFit& fit) {
  SplinedLens lens;
  lens.lensmodel = fit.config.lensmodel();
  lens.nx = fit.config.nx;
  lens.intrinsics = fit.intrinsics;
  lens.rms_px = fit.rms_px;
  lens.max_px = fit.max_px;
  lens.samples = fit.samples;
  return lens;
}

}  // namespace

CameramodelExport cameramodel_export(const Calibration& cal, const Observations& obs,
                                     const std::optional<Pose>& cam_from_ref) {
  CameramodelExport out{"", "LENSMODEL_OPENCV8", cal.opencv_fit_rms_px, cal.opencv_fit_max_px};
  const SplinedReason reason = splined_export_reason(cal);
  if (reason.kind == SplinedReason::Kind::None) {
    out.text = format_cameramodel_opencv8(cal, cam_from_ref);
    return out;
  }
  std::string why_not;
  try {
    const SplinedFit fit = fit_splined_stereographic(cal, obs);
    // Past 80 degrees OPENCV8's figures leave out the rays it cannot hold: the spline always.
    if (reason.kind == SplinedReason::Kind::Incidence || fit.max_px < cal.opencv_fit_max_px) {
      const SplinedLens lens = splined_lens(fit);
      out.text = format_cameramodel_splined(cal, lens, reason.text, cam_from_ref);
      out.lensmodel = lens.lensmodel;
      out.rms_px = fit.rms_px;
      out.max_px = fit.max_px;
      return out;
    }
    why_not = "its max error " + g17(fit.max_px) + " px is not below OPENCV8's";
  } catch (const NumericalError& e) {
    why_not = e.what();
  }
  // OPENCV8 after all, saying why (the second line of the file).
  out.text = format_cameramodel_opencv8(cal, cam_from_ref);
  out.text.insert(out.text.find('\n') + 1, "# not LENSMODEL_SPLINED_STEREOGRAPHIC although " + reason.text + ": " + why_not + "\n");
  return out;
}

void write_cameramodel(const std::string& path, const Calibration& cal, const Observations& obs,
                       const std::optional<Pose>& cam_from_ref) {
  write_file_atomic(path, cameramodel_export(cal, obs, cam_from_ref).text);
}

}  // namespace decal

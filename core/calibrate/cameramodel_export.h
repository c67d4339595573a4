// The export of `decal calibrate --cameramodel`: which mrcal lens model holds the calibration,
// and the fit that model needs; the file formats are core/io/cameramodel_io.h.
//
// LENSMODEL_OPENCV8 (K and Calibration::opencv8) when it holds the lens: splined_export_reason
// (core/calibrate/splined_fit.h) finds no reason against it (below 80 degrees, and its fit
// within twice the calibration's RMS). Else LENSMODEL_SPLINED_STEREOGRAPHIC fitted to the
// native model over the observed region (fit_splined_stereographic): always when the corners
// reach past 80 degrees, and otherwise only when the spline's max error is below OPENCV8's.
// When the spline is not written after all, the OPENCV8 file's second line says why.
#pragma once
#include <optional>
#include <string>

#include "core/camera/calibration.h"
#include "core/observations.h"
#include "core/types.h"

namespace decal {

// The file's text, the lens model it holds ("LENSMODEL_OPENCV8", "LENSMODEL_SPLINED_STEREOGRAPHIC_...")
// and that model's error against the native one over the observed region (px; OPENCV8's: the
// opencv_fit figures).
struct CameramodelExport {
  std::string text;
  std::string lensmodel;
  double rms_px = 0, max_px = 0;
};
// Chooses as above. Throws as write_cameramodel does.
CameramodelExport cameramodel_export(const Calibration& cal, const Observations& obs,
                                     const std::optional<Pose>& cam_from_ref = std::nullopt);

// Chooses as above and writes `path` atomically; `obs` gives the observed region. Throws as
// the writers of core/io/cameramodel_io.h and fit_splined_stereographic do.
void write_cameramodel(const std::string& path, const Calibration& cal, const Observations& obs,
                       const std::optional<Pose>& cam_from_ref = std::nullopt);

}  // namespace decal

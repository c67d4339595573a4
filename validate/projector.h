// mrcal's models as Projectors (core/calibrate/projector.h: a camera model seen only through
// projection), so that decal's native model and any mrcal model can be compared the same way
// (core/calibrate/projection_diff.h).
#pragma once
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/calibrate/projector.h"
#include "core/camera/calibration.h"

namespace decal::validate {

// An mrcal model through mrcal_project / mrcal_unproject. `text` is a .cameramodel file's
// content; `name` is used in messages. Throws InputError when libmrcal cannot parse it.
std::unique_ptr<Projector> make_mrcal_projector(const std::string& text, const std::string& name);

// A model to check, loaded from a file: decal's YAML (%YAML:1.0 ...) or an mrcal
// .cameramodel. reprojection_rms_px is decal's avg_reprojection_error for a YAML, the RMS
// that decal's own .cameramodel export states in its comment, else empty (an mrcal model's
// optimization_inputs are read separately, see mrcal_fit.h).
struct LoadedModel {
  std::unique_ptr<Projector> projector;
  std::optional<double> reprojection_rms_px;
  bool is_cameramodel = false;
  std::string path;
};
LoadedModel load_model(const std::string& path);

}  // namespace decal::validate

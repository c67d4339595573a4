// A camera model seen only through projection, so that decal's native model and any mrcal
// model can be compared the same way (validate/projection_diff.h).
//
//   project(v)   camera-frame vector v (any length) -> pixel q; nullopt where the model
//                cannot project it (behind a pin-hole camera, outside the valid domain).
//   unproject(q) pixel q -> unit camera-frame direction v; nullopt where it fails.
// Pixel (0,0) is the centre of the top-left pixel (decal's and mrcal's convention).
#pragma once
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"

namespace decal::validate {

class Projector {
 public:
  virtual ~Projector() = default;
  virtual std::optional<cv::Point2d> project(const cv::Vec3d& v) const = 0;
  virtual std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const = 0;
  virtual cv::Size imager_size() const = 0;
  // "decal:<distortion model>" or mrcal's full lens model name.
  virtual std::string lensmodel() const = 0;
  // fx fy cx cy of the model's core (pin-hole or stereographic core for mrcal models).
  virtual cv::Vec4d fxycxy() const = 0;
};

// decal's native model through Calibration::project/unproject (pin-hole based: v.z > 0).
std::unique_ptr<Projector> make_decal_projector(const Calibration& cal);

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

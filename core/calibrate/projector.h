// A camera model seen only through projection, so that decal's native model and any other
// model (mrcal's, a simulator's true lens) can be compared the same way
// (core/calibrate/projection_diff.h).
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

namespace decal {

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

// decal's native model through its Camera (core/camera/camera.h): rays at and past 90
// degrees off the axis count for models that see there (core/camera/model.h).
std::unique_ptr<Projector> make_decal_projector(const Calibration& cal);

}  // namespace decal

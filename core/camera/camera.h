// One camera: the pin-hole matrix K, the lens distortion and the image size.
//
// Projection of a camera-frame point X:
//   x = (X/Z, Y/Z)
//   Normalized-domain distortion: q = K * distort(x); for models that see past 90 degrees
//                                 q = K * project_ray(X) (core/camera/model.h)
//   Pixel-domain distortion:      q = distort(K * x)
//   No distortion (pin-hole):     q = K * x
// with K = [fx skew cx; 0 fy cy; 0 0 1]. Pixel (0,0) is the centre of the top-left pixel.
#pragma once
#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include "core/camera/model.h"

namespace decal {

struct Camera {
  cv::Matx33d K = cv::Matx33d::eye();              // K(0,1) is the skew
  std::shared_ptr<DistortionModel> distortion;      // may be null: a pin-hole camera
  int image_width = 0, image_height = 0;            // px

  // Camera-frame point -> pixel. nullopt where the model is not valid.
  std::optional<cv::Point2d> project(const cv::Point3d& X_cam) const;
  // Pixel -> normalized ideal coordinates (X/Z, Y/Z). nullopt outside the valid domain
  // (and for rays at or past 90 degrees off the axis, which have none).
  std::optional<cv::Point2d> unproject(const cv::Point2d& q) const;
  // Pixel -> unit ray in the camera frame, past 90 degrees too for models that see there.
  std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& q) const;
};

// Pixel <-> normalized with K (skew included).
cv::Point2d apply_K(const cv::Matx33d& K, const cv::Point2d& x);
cv::Point2d apply_K_inverse(const cv::Matx33d& K, const cv::Point2d& q);

}  // namespace decal

// One camera: the pin-hole matrix K, the lens distortion and the image size.
//
// Projection of a camera-frame ray X (any length):
//   x = (X/Z, Y/Z)
//   Normalized-domain distortion: q = K * distort(x); for models that see past 90 degrees
//                                 q = K * project_ray(X) (core/camera/model.h), Z <= 0 included
//   Pixel-domain distortion:      q = distort(K * x)
//   No distortion (pin-hole):     q = K * x
// with K = [fx skew cx; 0 fy cy; 0 0 1]. Pixel (0,0) is the centre of the top-left pixel.
//
// The camera's parameter vector (the columns of d_pixel_d_params):
//   fx fy cx cy skew | k_1..k_N (the model's params()) | c_x c_y (the distortion centre)
// always 5 + N + 2 columns; the centre's are zero for a model without a centre (and N = 0
// for a pin-hole camera).
#pragma once
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera/model.h"

namespace decal {

// d pixel / d (camera parameters), stored inline (at most 5 + 18 + 2, and 2 more columns
// for callers that append their own, e.g. the board's bow).
using CameraParamsJacobian =
    Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::ColMajor, 2, 5 + kMaxDistortionParams + 4>;

struct Camera {
  cv::Matx33d K = cv::Matx33d::eye();              // K(0,1) is the skew
  std::shared_ptr<DistortionModel> distortion;      // may be null: a pin-hole camera
  int image_width = 0, image_height = 0;            // px

  // Camera-frame ray -> pixel, with the Jacobians w.r.t. the ray (2x3) and the parameter
  // vector above (2 x (5 + N + 2)); null pointers skip them. nullopt outside the model's
  // domain (behind a pin-hole-plane camera, past the lens' field of view). `near`, when
  // given, is a pixel expected close to the answer (the detected corner): a model that
  // inverts iteratively starts there (same result, fewer iterations).
  std::optional<cv::Point2d> project(const Eigen::Vector3d& ray, Eigen::Matrix<double, 2, 3>* d_pixel_d_ray,
                                     CameraParamsJacobian* d_pixel_d_params,
                                     const cv::Point2d* near = nullptr) const;
  // The same map without Jacobians, through the model's distort() / project_ray().
  std::optional<cv::Point2d> project(const cv::Point3d& X_cam) const;
  // Pixel -> unit ray in the camera frame, past 90 degrees too for models that see there.
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const;
  // Pixel -> normalized ideal coordinates (X/Z, Y/Z). nullopt outside the valid domain
  // (and for rays at or past 90 degrees off the axis, which have none).
  std::optional<cv::Point2d> unproject_to_plane(const cv::Point2d& q) const;
  // The number of parameters: 5 + N + 2.
  int num_params() const { return 5 + (distortion ? static_cast<int>(distortion->params().size()) : 0) + 2; }
};

// Pixel <-> normalized with K (skew included).
cv::Point2d apply_K(const cv::Matx33d& K, const cv::Point2d& x);
cv::Point2d apply_K_inverse(const cv::Matx33d& K, const cv::Point2d& q);

}  // namespace decal

// Undistortion of images through a calibration's native model: the pin-hole camera the
// undistorted image is taken with (new_camera_matrix) and cv::remap's maps to it.
//
// The maps are OpenCV's convention (cv::remap, cv::initUndistortRectifyMap): for each pixel
// (u, v) of the undistorted image, the pixel of the source image it comes from:
//   x = new_K^-1 (u, v, 1),  (map1, map2)(v, u) = Calibration::project(x, y, 1)
// i.e. decal's own model (never the OpenCV-8 fit of the YAML), so a map entry is what
// `decal map --distort` gives for the ideal pixel K x. Rays the model cannot project
// (outside its valid domain) get (-1, -1): cv::remap fills them with the border value.
#pragma once
#include <optional>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"

namespace decal {

// cv::getOptimalNewCameraMatrix's free scaling: alpha = 0 keeps only valid pixels (the
// largest axis-aligned rectangle inside the undistorted image border fills the image),
// alpha = 1 keeps every source pixel (the bounding box of the undistorted border fills it),
// in between linearly. The border is sampled at 129 points per side (OpenCV: 9) and
// mapped onto pixel centres 0..W-1 (OpenCV 4.6 samples 0..W and so shrinks f by
// (W-1)/W even without distortion; here no distortion gives back K).
// nullopt when a border pixel does not unproject (the model's valid domain ends inside
// the image, as for lenses that see 90 degrees or more off axis): use fov_camera_matrix.
std::optional<cv::Matx33d> alpha_camera_matrix(const Calibration& cal, cv::Size size, double alpha);

// Pin-hole of horizontal field of view `fov_deg` (0 < fov_deg < 180) across the image's
// width W (pixel edges -0.5 .. W-0.5), square pixels, principal point at the image centre.
cv::Matx33d fov_camera_matrix(cv::Size size, double fov_deg);

struct UndistortMaps {
  cv::Mat map1, map2;  // CV_32FC1, source x and y of each output pixel
};

// The maps of an output image of `size` taken with `new_K` (see above).
UndistortMaps undistort_maps(const Calibration& cal, const cv::Matx33d& new_K, cv::Size size);

// cv::remap of `image` with the maps: bilinear, black outside the source image.
cv::Mat remap_image(const cv::Mat& image, const UndistortMaps& maps);

}  // namespace decal

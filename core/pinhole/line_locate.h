// Pose correction of a ground robot from one observed line segment with known endpoints
// (Ma-Chen-Moore 2003 section IV-C, eq. 17-22: non-iterative yellow-line alignment).
//
// Given the believed camera pose camera_from_world (OpenCV rvec, tvec: X_c = R X_w + t,
// the YAML's extrinsics convention), the segment's endpoints A1, B1 on the ground plane
// Z = 0 (world units), and their observed distorted pixels:
//   1. undistort each pixel with the calibration's model (x = unproject(q): analytic for
//      poly-r-r2) and intersect its ray with Z = 0 using the believed pose -> A2, B2
//      (eq. 17-18; the ray must meet the ground in front of the camera);
//   2. the robot moves on the ground, so the true pose differs from the believed one by a
//      planar motion G of the world (rotation dtheta about world Z, translation (gx, gy)):
//      world_from_camera_true = G * world_from_camera_believed, and then A1 = G A2,
//      B1 = G B2 exactly (eq. 19-21);
//   3. dtheta = the angle from A2->B2 to A1->B1 (eq. 22); (gx, gy) = centroid(A1, B1) -
//      Rz(dtheta) centroid(A2, B2) (the least-squares translation given dtheta; the paper
//      uses endpoint A alone, identical for exact pixels, half the variance with noise).
// Results: yaw_correction = dtheta (true heading = believed + dtheta), the camera centre's
// ground shift C_true - C_believed (X, Y), and the corrected camera_from_world
// R' = R Rz(dtheta)^T, t' = t - R' (gx, gy, 0).
#pragma once
#include <optional>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"

namespace decal {

struct LineObservation {
  Pose camera_from_world;            // believed
  cv::Point2d world_a, world_b;      // A1, B1 on Z = 0
  cv::Point2d pixel_a, pixel_b;      // observed (distorted) pixels of A1, B1
};

struct LineCorrection {
  double yaw_correction_rad = 0;     // dtheta
  cv::Point2d ground_translation;    // (gx, gy) of G
  cv::Point2d camera_shift;          // C_true - C_believed on the ground (X, Y)
  cv::Point2d mapped_a, mapped_b;    // A2, B2
  Pose corrected_camera_from_world;
};

// Where the ray of `pixel` meets Z = 0 with pose camera_from_world; std::nullopt when the
// pixel is outside the model's valid domain or the ray does not meet the ground in front
// of the camera.
std::optional<cv::Point2d> ground_point(const Calibration& cal, const Pose& camera_from_world,
                                        const cv::Point2d& pixel);

// Throws InputError for a zero-length world segment, NumericalError when a ray misses the
// ground or the mapped segment has zero length.
LineCorrection locate_line(const Calibration& cal, const LineObservation& obs);

}  // namespace decal

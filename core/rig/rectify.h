// Stereo rectification of two cameras of a rig: a rotation of each camera into one common
// rectified frame whose x axis is the baseline, so that epipolar lines become image rows, and
// a projection of that frame onto the rectified images.
//
// Pair: cameras a (first, "left") and b; X_b = R X_a + T with R, T from their cam_from_ref
// (OpenCV stereoCalibrate's R, T; T in the board's length unit). R_k below is OpenCV's R1 / R2:
// the rotation from camera k's frame into the rectified frame, d_rect = R_k X_k.
//
// Pin-hole: R1, R2, P1, P2, Q of cv::stereoRectify (CALIB_ZERO_DISPARITY, free scaling alpha in
// [0, 1] or -1 for OpenCV's default) on K and the OpenCV-8 coefficients (the YAML's
// distortion_coefficients), or of cv::fisheye::stereoRectify (CALIB_ZERO_DISPARITY,
// balance = max(alpha, 0), fov_scale 1) when both cameras are
// kannala-brandt (cv::fisheye's law, exact). P2(0,3) = -f' B (B in the board unit).
// A rectified pixel q = (u, v) is the ray d = K'^-1 (u, v, 1), K' = P(:, 0:3).
//
// Latitude-longitude (mrcal-stereo's LENSMODEL_LATLON idea, for fisheyes, where a pin-hole
// cannot hold rays near or past 90 degrees): the rectified frame has x = the baseline
// direction (centre of a to centre of b), z = the mean of the two optical axes made orthogonal
// to x, y = z x x. A ray d = (dx, dy, dz) has
//   azimuth   az = asin(dx / |d|)              (angle out of the plane normal to the baseline)
//   elevation el = atan2(dy, dz)               (which epipolar plane: a rotation about x)
// and the rectified pixel is (u, v) = f (az - az0, el - el0); every epipolar plane is one
// row, in both images. f (px per radian) is the mean of the two cameras' fx; az0, el0 and
// the image size cover the union of both cameras' fields (their borders' rays), within
// +-89 degrees, at most 4 times the input size per side (f shrinks when needed).
//
// Maps (cv::remap-ready, CV_32FC1 map1 = source x, map2 = source y; -1 where no ray
// projects): each rectified pixel's ray, rotated back into camera k by R_k^T, projected
// with the camera's native model (core/camera/camera.h). Pin-hole on a camera whose
// OpenCV model is its own (opencv8 without skew; kannala-brandt): cv::initUndistortRectifyMap
// / cv::fisheye::initUndistortRectifyMap with R_k, P_k, the same map.
//
// Vertical disparity: a corner seen by both cameras at one frame, each rectified through its
// camera's native unprojection and R_k, has rectified rows v_a, v_b; v_a - v_b is 0 for an
// exact rig (any point, any distance), so its RMS over the corners measures the rig.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"
#include "core/imaging/undistort.h"
#include "core/observations.h"
#include "core/rig/rig.h"

namespace decal {

// X_b = R X_a + T.
struct PairTransform {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{0, 0, 0};
};
PairTransform pair_transform(const Pose& a_from_ref, const Pose& b_from_ref);

enum class RectificationKind { Pinhole, LatLon };
std::string to_string(RectificationKind k);  // "pinhole" | "latlon"

struct Rectification {
  RectificationKind kind = RectificationKind::Pinhole;
  cv::Size size;                       // of the rectified images
  cv::Matx33d R[2];                    // camera a / b -> rectified frame
  double baseline = 0;                 // |T|, board unit
  // Pin-hole
  cv::Matx34d P[2];
  cv::Matx44d Q;
  bool opencv_fisheye = false;         // from cv::fisheye::stereoRectify
  // Latitude-longitude
  double f = 0, az0 = 0, el0 = 0;      // px per radian; angles (rad) of pixel (0, 0)

  // Rectified pixel of a ray in the rectified frame; nullopt behind a pin-hole.
  std::optional<cv::Point2d> project(const cv::Vec3d& d, int k) const;
  // The ray (rectified frame, unit) of a rectified pixel of camera k.
  cv::Vec3d ray(const cv::Point2d& q, int k) const;
};

// cv::stereoRectify / cv::fisheye::stereoRectify as above; `size` is the input image size.
// Throws NumericalError when OpenCV gives non-finite matrices.
Rectification rectify_pinhole(const Calibration& a, const Calibration& b, const PairTransform& t, double alpha);
Rectification rectify_latlon(const Calibration& a, const Calibration& b, const PairTransform& t);

// The largest angle (deg) between a camera's rectified optical axis and the rays of its image
// border, over both cameras and the border pixels that unproject (a fisheye's image circle
// ends inside the image; its rays there reach 90 degrees); nullopt when none of a camera's
// does. A pin-hole rectification is useful up to about kPinholeRectifyMaxDeg.
std::optional<double> rectified_border_angle_deg(const Calibration& a, const Calibration& b,
                                                 const Rectification& pinhole);
constexpr double kPinholeRectifyMaxDeg = 70.0;

// Pin-hole unless the border's rays reach kPinholeRectifyMaxDeg, then latitude-longitude.
Rectification rectify_auto(const Calibration& a, const Calibration& b, const PairTransform& t, double alpha);

// The maps of camera k (0 = a, 1 = b) as above.
UndistortMaps rectify_maps(const Calibration& cam, const Rectification& r, int k);

// A pixel of camera k in its rectified image; nullopt where it does not unproject or project.
std::optional<cv::Point2d> rectify_pixel(const Calibration& cam, const Rectification& r, int k, const cv::Point2d& q);

struct VerticalDisparity {
  int corners = 0;          // corners seen in both images and rectified
  int frames = 0;           // frames with at least one such corner
  double rms_px = 0, max_px = 0;  // of v_a - v_b
};

// Over the frames' view pairs (view of a, view of b; the same board order).
VerticalDisparity vertical_disparity(const Calibration& a, const Calibration& b, const Rectification& r,
                                     const std::vector<std::pair<const View*, const View*>>& frames);

}  // namespace decal

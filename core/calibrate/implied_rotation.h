// The rotation implied by two sets of intrinsics, fitted the way mrcal does it
// (mrcal 2.2, mrcal.implied_Rt10__from_unprojections with atinfinity = True; documented
// in mrcal's doc/differencing.org).
//
// Given pairs of unit vectors (v0_i from camera 0, v1_i from camera 1, unprojections of
// the same pixel), find the rotation R10 (camera0 -> camera1) minimising
//
//     sum_i  huber_s( x_i ),   x_i = 2 (1 - <R10 v0_i, v1_i>)  ~= theta_i^2,
//     huber_s(x) = x^2 for x <= s, 2 s x - s^2 beyond,   s = (5 deg)^2 in rad^2,
//
// which is what mrcal hands to scipy.optimize.least_squares(loss='huber',
// f_scale=(5 deg)^2): the residual is the squared angle between the rays, so the fit is
// quartic in the angle and points more than 5 deg off are down-weighted.
// mrcal starts from a random 1e-3 rotation; we start from the closed-form (Kabsch)
// rotation minimising sum x_i — deterministic, and exact when a pure rotation relates
// the two sets — and then minimise the cost above by Levenberg–Marquardt with
// iteratively reweighted Huber weights.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

namespace decal {

constexpr double kMrcalHuberScaleRad2 = (5.0 * CV_PI / 180.0) * (5.0 * CV_PI / 180.0);

struct RotationFit {
  cv::Matx33d R10 = cv::Matx33d::eye();
  int iterations = 0;
  double cost = 0;  // sum huber_s(x_i) at R10
};

// v0, v1: unit vectors, same length >= 3. Throws NumericalError with fewer pairs.
RotationFit fit_implied_rotation(const std::vector<cv::Vec3d>& v0, const std::vector<cv::Vec3d>& v1,
                                 double huber_scale = kMrcalHuberScaleRad2);

// Kabsch/Procrustes: the rotation R minimising sum |R a_i - b_i|^2.
cv::Matx33d closed_form_rotation(const std::vector<cv::Vec3d>& a, const std::vector<cv::Vec3d>& b);

}  // namespace decal

#include "core/calibration.h"

#include <opencv2/calib3d.hpp>

namespace decal {

cv::Point2d apply_K(const cv::Matx33d& K, const cv::Point2d& x) {
  return {K(0, 0) * x.x + K(0, 1) * x.y + K(0, 2), K(1, 1) * x.y + K(1, 2)};
}

cv::Point2d apply_K_inverse(const cv::Matx33d& K, const cv::Point2d& q) {
  const double y = (q.y - K(1, 2)) / K(1, 1);
  const double x = (q.x - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return {x, y};
}

std::optional<cv::Point2d> Calibration::project(const cv::Point3d& X) const {
  if (!(X.z > 0)) return std::nullopt;
  const cv::Point2d x(X.x / X.z, X.y / X.z);
  if (!distortion) return apply_K(K, x);
  if (distortion->domain() == DistortionModel::Domain::Normalized) {
    auto xd = distortion->distort(x);
    if (!xd) return std::nullopt;
    return apply_K(K, *xd);
  }
  return distortion->distort(apply_K(K, x));
}

std::optional<cv::Point2d> Calibration::unproject(const cv::Point2d& q) const {
  if (!distortion) return apply_K_inverse(K, q);
  if (distortion->domain() == DistortionModel::Domain::Normalized) {
    auto x = distortion->undistort(apply_K_inverse(K, q));
    if (!x) return std::nullopt;
    return *x;
  }
  auto qo = distortion->undistort(q);
  if (!qo) return std::nullopt;
  return apply_K_inverse(K, *qo);
}

std::optional<cv::Point2d> Calibration::project_board(const Pose& pose, const cv::Point3d& P) const {
  cv::Matx33d R;
  cv::Rodrigues(pose.rvec, R);
  const cv::Vec3d X = R * cv::Vec3d(P.x, P.y, P.z) + pose.tvec;
  return project(cv::Point3d(X[0], X[1], X[2]));
}

}  // namespace decal

#include "core/camera/camera.h"

namespace decal {

cv::Point2d apply_K(const cv::Matx33d& K, const cv::Point2d& x) {
  return {K(0, 0) * x.x + K(0, 1) * x.y + K(0, 2), K(1, 1) * x.y + K(1, 2)};
}

cv::Point2d apply_K_inverse(const cv::Matx33d& K, const cv::Point2d& q) {
  const double y = (q.y - K(1, 2)) / K(1, 1);
  const double x = (q.x - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return {x, y};
}

std::optional<cv::Point2d> Camera::project(const cv::Point3d& X) const {
  if (distortion && distortion->domain() == DistortionModel::Domain::Normalized && distortion->sees_past_90()) {
    const auto m = distortion->project_ray(cv::Vec3d(X.x, X.y, X.z));
    if (!m) return std::nullopt;
    return apply_K(K, *m);
  }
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

std::optional<cv::Point2d> Camera::unproject(const cv::Point2d& q) const {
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

std::optional<cv::Vec3d> Camera::unproject_ray(const cv::Point2d& q) const {
  if (distortion && distortion->domain() == DistortionModel::Domain::Normalized)
    return distortion->unproject_ray(apply_K_inverse(K, q));
  const auto x = unproject(q);
  if (!x) return std::nullopt;
  return cv::normalize(cv::Vec3d(x->x, x->y, 1.0));
}

}  // namespace decal

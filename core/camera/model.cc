#include "core/camera/model.h"

#include <cmath>

#include "core/error.h"

namespace decal {

void DistortionModel::require_finite_params(const std::vector<double>& p, size_t n) const {
  if (p.size() != n)
    throw InputError(name() + ": expected " + std::to_string(n) + " parameters, got " + std::to_string(p.size()));
  for (double v : p)
    if (!std::isfinite(v)) throw InputError(name() + ": parameters must be finite");
}

std::optional<cv::Point2d> DistortionModel::project_ray(const cv::Vec3d& X) const {
  if (!(X[2] > 0)) return std::nullopt;
  return distort({X[0] / X[2], X[1] / X[2]});
}

std::optional<cv::Point2d> DistortionModel::project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                       Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                       Matrix2Xd* d_out_d_params) const {
  if (!(X[2] > 0)) return std::nullopt;
  const double iz = 1.0 / X[2];
  Eigen::Matrix2d din;
  const auto m = distort_with_jacobians({X[0] * iz, X[1] * iz}, d_out_d_X ? &din : nullptr, d_out_d_params);
  if (m && d_out_d_X) {
    Eigen::Matrix<double, 2, 3> dx_dX;
    dx_dX << iz, 0, -X[0] * iz * iz, 0, iz, -X[1] * iz * iz;
    *d_out_d_X = din * dx_dX;
  }
  return m;
}

std::optional<cv::Vec3d> DistortionModel::unproject_ray(const cv::Point2d& m) const {
  const auto x = undistort(m);
  if (!x) return std::nullopt;
  return cv::normalize(cv::Vec3d(x->x, x->y, 1.0));
}

std::string to_string(DistortionModel::Domain d) {
  return d == DistortionModel::Domain::Pixel ? "pixel" : "normalized";
}

DistortionModel::Domain domain_from_string(const std::string& s) {
  if (s == "pixel") return DistortionModel::Domain::Pixel;
  if (s == "normalized") return DistortionModel::Domain::Normalized;
  throw InputError("unknown distortion domain '" + s + "' (expected pixel or normalized)");
}

}  // namespace decal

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

std::optional<cv::Point2d> Camera::project(const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* d_pixel_d_ray,
                                           CameraParamsJacobian* d_pixel_d_params, const cv::Point2d* near) const {
  const DistortionModel* model = distortion.get();
  const bool normalized = model && model->domain() == DistortionModel::Domain::Normalized;
  const bool want = d_pixel_d_ray || d_pixel_d_params;
  const double fx = K(0, 0), s = K(0, 1), fy = K(1, 1);
  Eigen::Matrix2d Kl;
  Kl << fx, s, 0, fy;
  Eigen::Matrix2d Din = Eigen::Matrix2d::Identity(), Dc = Eigen::Matrix2d::Zero();
  Matrix2Xd Dk(2, 0);
  // the parameter Jacobian's columns: fx fy cx cy skew, then the model's, then the centre
  auto params_jacobian = [&](int np) -> CameraParamsJacobian& {
    d_pixel_d_params->setZero(2, 5 + np + 2);
    return *d_pixel_d_params;
  };
  if (normalized && model->sees_past_90()) {
    // on rays: q = K m(X), no pin-hole plane
    Eigen::Matrix<double, 2, 3> dm_dX = Eigen::Matrix<double, 2, 3>::Zero();
    const auto m = model->project_ray_with_jacobians(X, want ? &dm_dX : nullptr, want ? &Dk : nullptr);
    if (!m) return std::nullopt;
    if (d_pixel_d_ray) *d_pixel_d_ray = Kl * dm_dX;
    if (d_pixel_d_params) {
      CameraParamsJacobian& J = params_jacobian(static_cast<int>(Dk.cols()));
      J.col(0) << m->x, 0;
      J.col(1) << 0, m->y;
      J.col(2) << 1, 0;
      J.col(3) << 0, 1;
      J.col(4) << m->y, 0;
      J.block(0, 5, 2, Dk.cols()) = Kl * Dk;
    }
    return apply_K(K, *m);
  }
  if (!(X[2] > 0)) return std::nullopt;
  const double iz = 1.0 / X[2];
  const cv::Point2d x(X[0] * iz, X[1] * iz);
  Eigen::Matrix2d dq_dx;
  cv::Point2d q;
  if (!model) {
    q = apply_K(K, x);
    dq_dx = Kl;
    if (d_pixel_d_params) {
      CameraParamsJacobian& J = params_jacobian(0);
      J.col(0) << x.x, 0;
      J.col(1) << 0, x.y;
      J.col(2) << 1, 0;
      J.col(3) << 0, 1;
      J.col(4) << x.y, 0;
    }
  } else if (normalized) {
    // q = K distort(x); the detected pixel in normalized coordinates starts an iterative distort
    const cv::Point2d xn = near ? apply_K_inverse(K, *near) : cv::Point2d();
    const auto xd = near ? model->distort_with_jacobians_near(x, xn, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                              want ? &Dc : nullptr)
                         : model->distort_with_jacobians(x, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                         want ? &Dc : nullptr);
    if (!xd) return std::nullopt;
    q = apply_K(K, *xd);
    dq_dx = Kl * Din;
    if (d_pixel_d_params) {
      const int np = static_cast<int>(Dk.cols());
      CameraParamsJacobian& J = params_jacobian(np);
      J.col(0) << xd->x, 0;
      J.col(1) << 0, xd->y;
      J.col(2) << 1, 0;
      J.col(3) << 0, 1;
      J.col(4) << xd->y, 0;
      J.block(0, 5, 2, np) = Kl * Dk;
      if (model->has_centre()) J.block(0, 5 + np, 2, 2) = Kl * Dc;
    }
  } else {
    // q = distort(K x)
    const cv::Point2d u = apply_K(K, x);
    const auto qd = near ? model->distort_with_jacobians_near(u, *near, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                              want ? &Dc : nullptr)
                         : model->distort_with_jacobians(u, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                         want ? &Dc : nullptr);
    if (!qd) return std::nullopt;
    q = *qd;
    dq_dx = Din * Kl;
    if (d_pixel_d_params) {
      const int np = static_cast<int>(Dk.cols());
      CameraParamsJacobian& J = params_jacobian(np);
      Eigen::Matrix<double, 2, 5> du_dK;
      du_dK << x.x, 0, 1, 0, x.y, 0, x.y, 0, 1, 0;
      J.block(0, 0, 2, 5) = Din * du_dK;
      J.block(0, 5, 2, np) = Dk;
      if (model->has_centre()) J.block(0, 5 + np, 2, 2) = Dc;
    }
  }
  if (d_pixel_d_ray) {
    // x = X/Z: dx/dX = [1/Z 0 -X/Z^2; 0 1/Z -Y/Z^2]
    Eigen::Matrix<double, 2, 3> dx_dX;
    dx_dX << iz, 0, -X[0] * iz * iz, 0, iz, -X[1] * iz * iz;
    *d_pixel_d_ray = dq_dx * dx_dX;
  }
  return q;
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

std::optional<cv::Point2d> Camera::unproject_to_plane(const cv::Point2d& q) const {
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

std::optional<cv::Vec3d> Camera::unproject(const cv::Point2d& q) const {
  if (distortion && distortion->domain() == DistortionModel::Domain::Normalized)
    return distortion->unproject_ray(apply_K_inverse(K, q));
  const auto x = unproject_to_plane(q);
  if (!x) return std::nullopt;
  return cv::normalize(cv::Vec3d(x->x, x->y, 1.0));
}

}  // namespace decal

// Checks of a model on rays, shared by the fisheye models' tests: over directions up to
// `max_theta` off the axis (past 90 degrees), project_ray -> unproject_ray gives the unit ray
// back, and project_ray_with_jacobians' analytic Jacobians (w.r.t. X and the parameters) match
// central differences (relative to the column's size where it exceeds 1). Returns the worst of each.
#pragma once
#include <cmath>
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "core/camera/model.h"
#include "core/camera/registry.h"

namespace decal::testing {

struct RayCheck {
  double trip = 0, plane = 0, jx = 0, jp = 0;  // worst errors
  double max_theta = 0;                        // the widest direction checked (rad)
};

inline RayCheck check_rays(const std::string& name, const std::vector<double>& params, double max_theta, int n = 300) {
  const auto model = make_distortion_model(name, params);
  const DistortionModel* diff = model.get();
  auto at = [&](const std::vector<double>& p, const Eigen::Vector3d& X) {
    return make_distortion_model(name, p)->project_ray({X[0], X[1], X[2]});
  };
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  RayCheck out;
  for (int i = 0; i < n; ++i) {
    // the axis, then directions spread up to max_theta, the last ones at its edge
    const double t = i == 0 ? 0.0 : (i > n - 10 ? 1.0 : U(rng)) * max_theta;
    const double phi = 2 * M_PI * U(rng), len = 0.5 + 3 * U(rng);
    out.max_theta = std::max(out.max_theta, t);
    const Eigen::Vector3d X = len * Eigen::Vector3d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
    Eigen::Matrix<double, 2, 3> Jx;
    Matrix2Xd Jp;
    const auto m = diff->project_ray_with_jacobians(X, &Jx, &Jp);
    INFO("theta " << t * 180 / M_PI << " deg");
    REQUIRE(m);
    REQUIRE(*m == *model->project_ray({X[0], X[1], X[2]}));
    const auto back = model->unproject_ray(*m);
    REQUIRE(back);
    out.trip = std::max(out.trip, cv::norm(*back - cv::normalize(cv::Vec3d(X[0], X[1], X[2]))));
    if (X[2] > 0) {  // below 90 degrees the ray form is the X/Z form
      const auto d = model->distort({X[0] / X[2], X[1] / X[2]});
      REQUIRE(d);
      out.plane = std::max(out.plane, cv::norm(*d - *m));
    }
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6 * len;
      Eigen::Vector3d a = X, b = X;
      a[k] += h;
      b[k] -= h;
      const cv::Point2d d = (*at(params, a) - *at(params, b)) / (2 * h);
      out.jx = std::max(out.jx, std::hypot(d.x - Jx(0, k), d.y - Jx(1, k)) / std::max(1.0, Jx.col(k).norm()));
    }
    for (size_t k = 0; k < params.size(); ++k) {
      const double h = 1e-7;
      auto pa = params, pb = params;
      pa[k] += h;
      pb[k] -= h;
      const cv::Point2d d = (*at(pa, X) - *at(pb, X)) / (2 * h);
      out.jp = std::max(out.jp, std::hypot(d.x - Jp(0, k), d.y - Jp(1, k)) / std::max(1.0, Jp.col(k).norm()));
    }
  }
  return out;
}

}  // namespace decal::testing

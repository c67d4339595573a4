#include "core/imaging/undistort.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace decal {

namespace {

constexpr int kBorderSamples = 129;  // per side of the image

struct Rect {
  double x0, y0, x1, y1;
};

}  // namespace

std::optional<cv::Matx33d> alpha_camera_matrix(const Calibration& cal, cv::Size size, double alpha) {
  if (size.width < 2 || size.height < 2) throw InputError("image size must be at least 2x2");
  const double inf = std::numeric_limits<double>::infinity();
  Rect inner{-inf, -inf, inf, inf}, outer{inf, inf, -inf, -inf};
  const double W = size.width - 1, H = size.height - 1;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < kBorderSamples; ++k) {
      const double t = static_cast<double>(k) / (kBorderSamples - 1);
      const cv::Point2d q = side == 0 ? cv::Point2d(0, t * H)     // left
                            : side == 1 ? cv::Point2d(W, t * H)   // right
                            : side == 2 ? cv::Point2d(t * W, 0)   // top
                                        : cv::Point2d(t * W, H);  // bottom
      const auto x = cal.unproject(q);
      if (!x || !std::isfinite(x->x) || !std::isfinite(x->y)) return std::nullopt;
      outer = {std::min(outer.x0, x->x), std::min(outer.y0, x->y), std::max(outer.x1, x->x),
               std::max(outer.y1, x->y)};
      if (side == 0) inner.x0 = std::max(inner.x0, x->x);
      if (side == 1) inner.x1 = std::min(inner.x1, x->x);
      if (side == 2) inner.y0 = std::max(inner.y0, x->y);
      if (side == 3) inner.y1 = std::min(inner.y1, x->y);
    }
  // A border that folds over itself (x of the left side right of the right side's) is no
  // image of a lens the pin-hole can show.
  if (!(inner.x1 > inner.x0 && inner.y1 > inner.y0)) return std::nullopt;
  auto fill = [&](const Rect& r) {
    const double fx = W / (r.x1 - r.x0), fy = H / (r.y1 - r.y0);
    return cv::Vec4d(fx, fy, -fx * r.x0, -fy * r.y0);
  };
  const cv::Vec4d p = fill(inner) * (1 - alpha) + fill(outer) * alpha;
  return cv::Matx33d(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
}

cv::Matx33d fov_camera_matrix(cv::Size size, double fov_deg) {
  if (!(fov_deg > 0 && fov_deg < 180)) throw InputError("field of view must be in (0, 180) degrees");
  const double f = 0.5 * size.width / std::tan(0.5 * fov_deg * CV_PI / 180.0);
  return cv::Matx33d(f, 0, 0.5 * (size.width - 1), 0, f, 0.5 * (size.height - 1), 0, 0, 1);
}

UndistortMaps undistort_maps(const Calibration& cal, const cv::Matx33d& new_K, cv::Size size) {
  UndistortMaps m;
  m.map1.create(size, CV_32FC1);
  m.map2.create(size, CV_32FC1);
  for (int v = 0; v < size.height; ++v) {
    float* mx = m.map1.ptr<float>(v);
    float* my = m.map2.ptr<float>(v);
    for (int u = 0; u < size.width; ++u) {
      const cv::Point2d x = apply_K_inverse(new_K, cv::Point2d(u, v));
      const auto q = cal.project({x.x, x.y, 1.0});
      const bool ok = q && std::abs(q->x) < 1e7 && std::abs(q->y) < 1e7;
      mx[u] = ok ? static_cast<float>(q->x) : -1.f;
      my[u] = ok ? static_cast<float>(q->y) : -1.f;
    }
  }
  return m;
}

cv::Mat remap_image(const cv::Mat& image, const UndistortMaps& maps) {
  cv::Mat out;
  cv::remap(image, out, maps.map1, maps.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace decal

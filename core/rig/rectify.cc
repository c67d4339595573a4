// The pin-hole rectification is OpenCV's (cv::stereoRectify, cv::fisheye::stereoRectify and
// their initUndistortRectifyMap). The latitude-longitude one is written here: OpenCV has none,
// and mrcal's (mrcal.rectified_system) is Python only.
#include "core/rig/rectify.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {
namespace {

constexpr double kMaxLatLonDeg = 89.0;
constexpr int kMaxSizeFactor = 4;

cv::Matx33d rotation(const cv::Vec3d& rvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  return R;
}

bool finite(const cv::Mat& m) { return cv::checkRange(m); }

// Pixels along the image border, 64 per side.
std::vector<cv::Point2d> border_pixels(const Calibration& cam) {
  const double w = cam.camera.image_width - 1, h = cam.camera.image_height - 1;
  std::vector<cv::Point2d> q;
  for (int i = 0; i <= 64; ++i) {
    const double s = i / 64.0;
    q.insert(q.end(), {{s * w, 0}, {s * w, h}, {0, s * h}, {w, s * h}});
  }
  return q;
}

// cv::fisheye's K and D when the camera's native model is cv::fisheye's law.
std::optional<std::vector<double>> fisheye_D(const Calibration& cam) {
  if (!cam.camera.distortion || cam.camera.K(0, 1) != 0.0) return std::nullopt;
  return cam.camera.distortion->fisheye_equivalent();
}

// OpenCV's 8 coefficients when they are the camera's native model (no skew: OpenCV ignores it).
std::optional<std::vector<double>> exact_opencv8(const Calibration& cam) {
  if (cam.camera.K(0, 1) != 0.0) return std::nullopt;
  if (!cam.camera.distortion) return std::vector<double>(8, 0.0);
  return cam.camera.distortion->opencv8_equivalent();
}

cv::Matx33d K_of(const cv::Matx34d& P) {
  return {P(0, 0), P(0, 1), P(0, 2), P(1, 0), P(1, 1), P(1, 2), P(2, 0), P(2, 1), P(2, 2)};
}

}  // namespace

std::string to_string(RectificationKind k) { return k == RectificationKind::LatLon ? "latlon" : "pinhole"; }

PairTransform pair_transform(const Pose& a_from_ref, const Pose& b_from_ref) {
  const cv::Matx33d Ra = rotation(a_from_ref.rvec), Rb = rotation(b_from_ref.rvec);
  PairTransform t;
  t.R = Rb * Ra.t();
  t.T = b_from_ref.tvec - t.R * a_from_ref.tvec;
  return t;
}

std::optional<cv::Point2d> Rectification::project(const cv::Vec3d& d, int k) const {
  if (kind == RectificationKind::Pinhole) {
    const cv::Vec3d p = K_of(P[k]) * d;
    if (!(p[2] > 0)) return std::nullopt;
    return cv::Point2d(p[0] / p[2], p[1] / p[2]);
  }
  const double n = cv::norm(d);
  if (!(n > 0)) return std::nullopt;
  const double az = std::asin(std::clamp(d[0] / n, -1.0, 1.0)), el = std::atan2(d[1], d[2]);
  return cv::Point2d(f * (az - az0), f * (el - el0));
}

cv::Vec3d Rectification::ray(const cv::Point2d& q, int k) const {
  if (kind == RectificationKind::Pinhole) return cv::normalize(K_of(P[k]).inv() * cv::Vec3d(q.x, q.y, 1.0));
  const double az = az0 + q.x / f, el = el0 + q.y / f;
  return {std::sin(az), std::cos(az) * std::sin(el), std::cos(az) * std::cos(el)};
}

Rectification rectify_pinhole(const Calibration& a, const Calibration& b, const PairTransform& t, double alpha) {
  const cv::Size size(a.camera.image_width, a.camera.image_height);
  if (size != cv::Size(b.camera.image_width, b.camera.image_height))
    throw InputError("pin-hole rectification: the cameras' image sizes differ (" + std::to_string(a.camera.image_width) + "x" +
                     std::to_string(a.camera.image_height) + ", " + std::to_string(b.camera.image_width) + "x" +
                     std::to_string(b.camera.image_height) + "): use the latitude-longitude rectification");
  Rectification r;
  r.kind = RectificationKind::Pinhole;
  r.size = size;
  r.baseline = cv::norm(t.T);
  cv::Mat R1, R2, P1, P2, Q;
  const cv::Mat R(t.R), T(t.T), Ka(a.camera.K), Kb(b.camera.K);
  const auto Da = fisheye_D(a), Db = fisheye_D(b);
  if (Da && Db) {
    r.opencv_fisheye = true;
    cv::fisheye::stereoRectify(Ka, *Da, Kb, *Db, size, R, T, R1, R2, P1, P2, Q, cv::fisheye::CALIB_ZERO_DISPARITY, size,
                               std::max(alpha, 0.0), 1.0);
  } else {
    cv::stereoRectify(Ka, a.opencv8, Kb, b.opencv8, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, alpha, size);
  }
  if (!finite(R1) || !finite(R2) || !finite(P1) || !finite(P2) || !finite(Q))
    throw NumericalError("pin-hole rectification: OpenCV's stereoRectify gave non-finite matrices");
  R1.convertTo(R1, CV_64F);
  R2.convertTo(R2, CV_64F);
  P1.convertTo(P1, CV_64F);
  P2.convertTo(P2, CV_64F);
  Q.convertTo(Q, CV_64F);
  r.R[0] = cv::Matx33d(R1);
  r.R[1] = cv::Matx33d(R2);
  r.P[0] = cv::Matx34d(P1);
  r.P[1] = cv::Matx34d(P2);
  r.Q = cv::Matx44d(Q);
  return r;
}

Rectification rectify_latlon(const Calibration& a, const Calibration& b, const PairTransform& t) {
  Rectification r;
  r.kind = RectificationKind::LatLon;
  r.baseline = cv::norm(t.T);
  if (!(r.baseline > 0)) throw InputError("latitude-longitude rectification: the cameras share one centre (T = 0)");
  // In camera a's frame: b's centre and both optical axes.
  const cv::Vec3d x = cv::normalize(-(t.R.t() * t.T));
  const cv::Vec3d axes = cv::Vec3d(0, 0, 1) + t.R.t() * cv::Vec3d(0, 0, 1);
  cv::Vec3d z = axes - axes.dot(x) * x;
  if (!(cv::norm(z) > 1e-9)) throw InputError("latitude-longitude rectification: the cameras look along their baseline");
  z = cv::normalize(z);
  const cv::Vec3d y = z.cross(x);
  const cv::Matx33d rect_from_a(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  r.R[0] = rect_from_a;
  r.R[1] = rect_from_a * t.R.t();

  r.f = 0.5 * (a.camera.K(0, 0) + b.camera.K(0, 0));
  // The union of the fields: the border and an inner grid of each image (a fisheye's image
  // circle may end inside the border).
  double az_min = HUGE_VAL, az_max = -HUGE_VAL, el_min = HUGE_VAL, el_max = -HUGE_VAL;
  const Calibration* cams[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    std::vector<cv::Point2d> q = border_pixels(*cams[k]);
    for (int i = 0; i <= 32; ++i)
      for (int j = 0; j <= 32; ++j) q.emplace_back(i * (cams[k]->camera.image_width - 1) / 32.0, j * (cams[k]->camera.image_height - 1) / 32.0);
    for (const cv::Point2d& p : q) {
      const auto X = cams[k]->unproject_ray(p);
      if (!X) continue;
      const cv::Vec3d d = r.R[k] * *X;
      const double n = cv::norm(d);
      const double az = std::asin(std::clamp(d[0] / n, -1.0, 1.0)), el = std::atan2(d[1], d[2]);
      az_min = std::min(az_min, az), az_max = std::max(az_max, az);
      el_min = std::min(el_min, el), el_max = std::max(el_max, el);
    }
  }
  if (!(az_max > az_min && el_max > el_min))
    throw NumericalError("latitude-longitude rectification: the cameras' images do not unproject");
  const double lim = kMaxLatLonDeg * CV_PI / 180;
  az_min = std::max(az_min, -lim), az_max = std::min(az_max, lim);
  el_min = std::max(el_min, -lim), el_max = std::min(el_max, lim);
  const int max_w = kMaxSizeFactor * std::max(a.camera.image_width, b.camera.image_width);
  const int max_h = kMaxSizeFactor * std::max(a.camera.image_height, b.camera.image_height);
  r.f = std::min({r.f, (max_w - 1) / (az_max - az_min), (max_h - 1) / (el_max - el_min)});
  r.az0 = az_min;
  r.el0 = el_min;
  r.size = cv::Size(static_cast<int>(std::ceil((az_max - az_min) * r.f)) + 1,
                    static_cast<int>(std::ceil((el_max - el_min) * r.f)) + 1);
  return r;
}

std::optional<double> rectified_border_angle_deg(const Calibration& a, const Calibration& b,
                                                 const Rectification& pinhole) {
  double worst = 0;
  const Calibration* cams[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    int unprojected = 0;
    for (const cv::Point2d& q : border_pixels(*cams[k])) {
      // outside the model's domain: a fisheye's image circle, or a fit that folds short of the corners
      const auto X = cams[k]->unproject_ray(q);
      if (!X) continue;
      const cv::Vec3d d = pinhole.R[k] * *X;
      worst = std::max(worst, std::acos(std::clamp(d[2] / cv::norm(d), -1.0, 1.0)) * 180 / CV_PI);
      ++unprojected;
    }
    if (unprojected == 0) return std::nullopt;
  }
  return worst;
}

Rectification rectify_auto(const Calibration& a, const Calibration& b, const PairTransform& t, double alpha) {
  if (a.camera.image_width == b.camera.image_width && a.camera.image_height == b.camera.image_height) {
    try {
      Rectification r = rectify_pinhole(a, b, t, alpha);
      const auto angle = rectified_border_angle_deg(a, b, r);
      if (angle && *angle < kPinholeRectifyMaxDeg) return r;
    } catch (const NumericalError&) {
    }
  }
  return rectify_latlon(a, b, t);
}

UndistortMaps rectify_maps(const Calibration& cam, const Rectification& r, int k) {
  UndistortMaps maps;
  const cv::Mat Rk(r.R[k]), Pk(r.P[k]), K(cam.camera.K);
  if (r.kind == RectificationKind::Pinhole) {
    if (const auto D = fisheye_D(cam)) {
      cv::fisheye::initUndistortRectifyMap(K, *D, Rk, Pk, r.size, CV_32FC1, maps.map1, maps.map2);
      return maps;
    }
    if (const auto D = exact_opencv8(cam)) {
      cv::initUndistortRectifyMap(K, *D, Rk, Pk, r.size, CV_32FC1, maps.map1, maps.map2);
      return maps;
    }
  }
  maps.map1.create(r.size, CV_32FC1);
  maps.map2.create(r.size, CV_32FC1);
  const cv::Matx33d cam_from_rect = r.R[k].t();
  cv::parallel_for_(cv::Range(0, r.size.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      float* m1 = maps.map1.ptr<float>(v);
      float* m2 = maps.map2.ptr<float>(v);
      for (int u = 0; u < r.size.width; ++u) {
        const cv::Vec3d X = cam_from_rect * r.ray(cv::Point2d(u, v), k);
        const auto q = cam.project(cv::Point3d(X[0], X[1], X[2]));
        m1[u] = q ? static_cast<float>(q->x) : -1.0f;
        m2[u] = q ? static_cast<float>(q->y) : -1.0f;
      }
    }
  });
  return maps;
}

std::optional<cv::Point2d> rectify_pixel(const Calibration& cam, const Rectification& r, int k, const cv::Point2d& q) {
  const auto X = cam.unproject_ray(q);
  if (!X) return std::nullopt;
  return r.project(r.R[k] * *X, k);
}

VerticalDisparity vertical_disparity(const Calibration& a, const Calibration& b, const Rectification& r,
                                     const std::vector<std::pair<const View*, const View*>>& frames) {
  VerticalDisparity out;
  double sse = 0;
  for (const auto& [va, vb] : frames) {
    const size_t n = std::min(va->points.size(), vb->points.size());
    int used = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!va->present(static_cast<int>(i)) || !vb->present(static_cast<int>(i))) continue;
      const auto qa = rectify_pixel(a, r, 0, va->points[i]), qb = rectify_pixel(b, r, 1, vb->points[i]);
      if (!qa || !qb) continue;
      const double dv = qa->y - qb->y;
      sse += dv * dv;
      out.max_px = std::max(out.max_px, std::abs(dv));
      ++used;
    }
    out.corners += used;
    out.frames += used > 0;
  }
  if (out.corners) out.rms_px = std::sqrt(sse / out.corners);
  return out;
}

}  // namespace decal

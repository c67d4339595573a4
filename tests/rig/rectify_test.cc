// Stereo rectification on synthetic pairs with known cameras: after rectification a point
// seen by both cameras lies on the same row (vertical disparity 0 up to the unprojection's
// 1e-9), the maps are the native model's projection of each rectified pixel's ray (and agree
// with OpenCV's own maps where OpenCV's model is the camera's), the latitude-longitude images
// hold a fisheye pair past 90 degrees, and auto picks it only there.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/rig/rectify.h"
#include "rig/synthetic_rig.h"

using namespace decal;
using namespace decal::test;

namespace {

constexpr double kExactPx = 1e-6;     // exact models, double precision through an iterative unprojection
constexpr double kFloatMapPx = 2e-3;  // CV_32FC1 maps hold ~1e-4 px at 640 px; OpenCV's own inverse adds a little

std::vector<std::pair<const View*, const View*>> pairs(const std::vector<View>& a, const std::vector<View>& b) {
  std::vector<std::pair<const View*, const View*>> out;
  for (size_t i = 0; i < a.size(); ++i) out.emplace_back(&a[i], &b[i]);
  return out;
}

// Largest |map(u, v) - native projection of the rectified ray| over a grid of rectified pixels.
double map_error(const Calibration& cam, const Rectification& r, int k, const UndistortMaps& maps, int* compared) {
  double worst = 0;
  *compared = 0;
  for (int v = 0; v < r.size.height; v += 17)
    for (int u = 0; u < r.size.width; u += 13) {
      const cv::Vec3d X = r.R[k].t() * r.ray(cv::Point2d(u, v), k);
      const auto q = cam.project(cv::Point3d(X[0], X[1], X[2]));
      if (!q || q->x < 0 || q->y < 0 || q->x > cam.camera.image_width - 1 || q->y > cam.camera.image_height - 1) continue;
      worst = std::max(worst, cv::norm(cv::Point2d(maps.map1.at<float>(v, u), maps.map2.at<float>(v, u)) - *q));
      ++*compared;
    }
  return worst;
}

}  // namespace

TEST_CASE("rectify: pair transform composes the cameras' cam_from_ref", "[rig][rectify]") {
  Pose a, b;
  a.rvec = {0.1, -0.2, 0.3};
  a.tvec = {10, -5, 2};
  b.rvec = {-0.05, 0.4, 0.1};
  b.tvec = {-100, 3, 7};
  const PairTransform t = pair_transform(a, b);
  cv::Matx33d Ra, Rb;
  cv::Rodrigues(a.rvec, Ra);
  cv::Rodrigues(b.rvec, Rb);
  const cv::Vec3d X_ref(13, -27, 900);
  const cv::Vec3d X_a = Ra * X_ref + a.tvec, X_b = Rb * X_ref + b.tvec;
  CHECK(cv::norm(t.R * X_a + t.T - X_b) < 1e-10);
}

TEST_CASE("rectify: pin-hole on an opencv8 pair aligns rows, maps equal the native model's", "[rig][rectify]") {
  const Rig rig = rig_test_rig({rig_test_camera("opencv8", {-0.28, 0.09, 0.001, -0.0005, 0, 0, 0, 0}, 540),
                                rig_test_camera("opencv8", {-0.25, 0.07, -0.0008, 0.0003, 0, 0, 0, 0}, 545)});
  const Calibration &a = rig.cameras[0].calibration, &b = rig.cameras[1].calibration;
  const Rectification r = rectify_pinhole(a, b, pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref), 0);
  CHECK(r.kind == RectificationKind::Pinhole);
  CHECK_FALSE(r.opencv_fisheye);
  CHECK(r.baseline == Approx(std::sqrt(120.0 * 120 + 9 + 4)).epsilon(1e-12));
  CHECK(r.P[1](0, 3) == Approx(-r.P[0](0, 0) * r.baseline).epsilon(1e-9));  // the right camera: -f B
  const auto va = rig_test_views(rig, 0), vb = rig_test_views(rig, 1);
  const VerticalDisparity vd = vertical_disparity(a, b, r, pairs(va, vb));
  CHECK(vd.frames == 5);
  CHECK(vd.corners > 200);
  CHECK(vd.max_px < kExactPx);
  // OpenCV's maps (the native model is OpenCV's) against the native projection of every ray
  for (int k = 0; k < 2; ++k) {
    int n = 0;
    CHECK(map_error(rig.cameras[k].calibration, r, k, rectify_maps(rig.cameras[k].calibration, r, k), &n) < kFloatMapPx);
    CHECK(n > 500);
  }
  CHECK(rectify_auto(a, b, pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref), 0).kind ==
        RectificationKind::Pinhole);
}

TEST_CASE("rectify: a rig with a rotation error leaves a vertical disparity", "[rig][rectify]") {
  Rig rig = rig_test_rig({rig_test_camera("opencv8", {-0.28, 0.09, 0, 0, 0, 0, 0, 0}, 540),
                          rig_test_camera("opencv8", {-0.25, 0.07, 0, 0, 0, 0, 0, 0}, 545)});
  const auto va = rig_test_views(rig, 0), vb = rig_test_views(rig, 1);
  rig.cameras[1].cam_from_ref.rvec[0] += 0.002;  // 0.11 degrees about x: rows shift by ~ f * 0.002 = 1.1 px
  const Calibration &a = rig.cameras[0].calibration, &b = rig.cameras[1].calibration;
  const Rectification r = rectify_pinhole(a, b, pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref), 0);
  const VerticalDisparity vd = vertical_disparity(a, b, r, pairs(va, vb));
  CHECK(vd.rms_px > 0.5);
  CHECK(vd.rms_px < 2.0);
}

TEST_CASE("rectify: kannala-brandt pair through cv::fisheye, maps equal the native model's", "[rig][rectify]") {
  const Rig rig = rig_test_rig({rig_test_camera("kannala-brandt", {0.02, -0.01, 0.003, -0.0005}, 300),
                                rig_test_camera("kannala-brandt", {0.015, -0.008, 0.002, -0.0004}, 305)});
  const Calibration &a = rig.cameras[0].calibration, &b = rig.cameras[1].calibration;
  const Rectification r = rectify_pinhole(a, b, pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref), 0);
  CHECK(r.opencv_fisheye);
  const auto va = rig_test_views(rig, 0), vb = rig_test_views(rig, 1);
  const VerticalDisparity vd = vertical_disparity(a, b, r, pairs(va, vb));
  CHECK(vd.corners > 200);
  CHECK(vd.max_px < kExactPx);
  for (int k = 0; k < 2; ++k) {
    int n = 0;
    CHECK(map_error(rig.cameras[k].calibration, r, k, rectify_maps(rig.cameras[k].calibration, r, k), &n) < kFloatMapPx);
    CHECK(n > 500);
  }
}

TEST_CASE("rectify: latitude-longitude on a double-sphere fisheye pair past 90 degrees", "[rig][rectify]") {
  // f 250 px over 640 px, xi -0.2, alpha 0.6: the image's corners see ~100 degrees off the axis
  const Rig rig = rig_test_rig({rig_test_camera("double-sphere", {-0.2, 0.6}, 160), rig_test_camera("double-sphere", {-0.18, 0.61}, 162)});
  const Calibration &a = rig.cameras[0].calibration, &b = rig.cameras[1].calibration;
  const PairTransform t = pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref);
  const Rectification r = rectify_auto(a, b, t, 0);
  REQUIRE(r.kind == RectificationKind::LatLon);
  // the baseline is the rectified x axis in both cameras: centre of b seen from a along +x
  const cv::Vec3d centre_b_in_a = -(t.R.t() * t.T);
  const cv::Vec3d along = r.R[0] * centre_b_in_a;
  CHECK(along[0] == Approx(r.baseline).epsilon(1e-12));
  CHECK(std::abs(along[1]) < 1e-9);
  CHECK(std::abs(along[2]) < 1e-9);
  // the same rectified frame: R_b = R_a R^T
  CHECK(cv::norm(r.R[1] - r.R[0] * t.R.t()) < 1e-12);
  // the field: more than 180 degrees of azimuth (within +-89) and a size within 4 x the input
  CHECK(r.size.width > 0.9 * r.f * CV_PI);
  CHECK(r.size.width <= 4 * 640);
  const auto va = rig_test_views(rig, 0), vb = rig_test_views(rig, 1);
  const VerticalDisparity vd = vertical_disparity(a, b, r, pairs(va, vb));
  CHECK(vd.corners > 200);
  CHECK(vd.max_px < kExactPx);
  // a point 100 degrees off camera a's axis, 2 m away: one row in both rectified images
  const cv::Vec3d X_a(2000 * std::sin(100 * CV_PI / 180), 300, 2000 * std::cos(100 * CV_PI / 180));
  const cv::Vec3d X_b = t.R * X_a + t.T;
  const auto qa = a.project(cv::Point3d(X_a[0], X_a[1], X_a[2])), qb = b.project(cv::Point3d(X_b[0], X_b[1], X_b[2]));
  REQUIRE(qa);
  REQUIRE(qb);
  const auto ra = rectify_pixel(a, r, 0, *qa), rb = rectify_pixel(b, r, 1, *qb);
  REQUIRE(ra);
  REQUIRE(rb);
  CHECK(ra->y == Approx(rb->y).margin(1e-6));
  CHECK(ra->x > rb->x);  // positive disparity for a point in front
  for (int k = 0; k < 2; ++k) {
    int n = 0;
    const UndistortMaps maps = rectify_maps(rig.cameras[k].calibration, r, k);
    CHECK(maps.map1.size() == r.size);
    CHECK(map_error(rig.cameras[k].calibration, r, k, maps, &n) < 1e-4);  // the native projection itself, in float
    CHECK(n > 500);
  }
}

TEST_CASE("rectify: eucm pair forced to pin-hole keeps rows aligned where it projects", "[rig][rectify]") {
  const Rig rig = rig_test_rig({rig_test_camera("eucm", {0.55, 1.1}, 300), rig_test_camera("eucm", {0.56, 1.05}, 302)});
  const Calibration &a = rig.cameras[0].calibration, &b = rig.cameras[1].calibration;
  const Rectification r = rectify_pinhole(a, b, pair_transform(rig.cameras[0].cam_from_ref, rig.cameras[1].cam_from_ref), 0);
  const auto va = rig_test_views(rig, 0), vb = rig_test_views(rig, 1);
  const VerticalDisparity vd = vertical_disparity(a, b, r, pairs(va, vb));
  CHECK(vd.corners > 200);
  CHECK(vd.max_px < kExactPx);
}

// Zhang's closed form: exact recovery without noise (skew included), degenerate view sets
// throw NumericalError naming the views.
#include <catch2/catch.hpp>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/calibrate/calibrate.h"
#include "core/pinhole/zhang.h"
#include "support/zhang_synthetic.h"

using namespace decal;

namespace {
test::Synthetic pinhole_views(const std::vector<Pose>& poses, double noise = 0.0) {
  Calibration cam;
  cam.camera.K = cv::Matx33d(800, 1.5, 322, 0, 790, 236, 0, 0, 1);
  return test::make_synthetic(cam, poses, noise, 3);
}
Pose pose(double rx, double ry, double rz, double z) {
  Pose p;
  p.rvec = cv::Vec3d(rx, ry, rz);
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  p.tvec = cv::Vec3d(0, 0, z) - R * cv::Vec3d(135, 105, 0);
  return p;
}
}  // namespace

TEST_CASE("Zhang closed form is exact on noise-free pin-hole views, skew included", "[zhang]") {
  const auto s = pinhole_views(test::synthetic_poses(5, 1));
  const ZhangInit z = zhang_closed_form(s.board, s.obs);
  CHECK(z.K(0, 0) == Approx(800).margin(1e-6));
  CHECK(z.K(1, 1) == Approx(790).margin(1e-6));
  CHECK(z.K(0, 1) == Approx(1.5).margin(1e-6));
  CHECK(z.K(0, 2) == Approx(322).margin(1e-6));
  CHECK(z.K(1, 2) == Approx(236).margin(1e-6));
  for (size_t v = 0; v < s.poses.size(); ++v) {
    CHECK(cv::norm(z.poses[v].tvec - s.poses[v].tvec) < 1e-4);  // mm at 600 mm; H is ~1e-8 exact
    CHECK(cv::norm(z.poses[v].rvec - s.poses[v].rvec) < 1e-6);
  }
}

TEST_CASE("Zhang closed form rejects degenerate view sets and names the views", "[zhang]") {
  SECTION("two views") {
    const auto s = pinhole_views({pose(0.3, 0.1, 0, 600), pose(-0.2, 0.3, 0.1, 600)});
    CHECK_THROWS_WITH(zhang_closed_form(s.board, s.obs),
                      Catch::Contains("at least 3 views") && Catch::Contains("img0.png, img1.png"));
  }
  SECTION("three views, two of them parallel") {
    const auto s = pinhole_views({pose(0.3, 0.1, 0, 600), pose(0.3, 0.1, 0, 750), pose(-0.2, 0.35, 0.1, 600)}, 0.1);
    CHECK_THROWS_AS(zhang_closed_form(s.board, s.obs), NumericalError);
    CHECK_THROWS_WITH(zhang_closed_form(s.board, s.obs),
                      Catch::Contains("parallel to each other: img0.png, img1.png"));
  }
  SECTION("boards parallel to the image plane") {
    const auto s = pinhole_views({pose(0, 0, 0, 600), pose(0, 0, 0.5, 650), pose(0, 0, -0.4, 700), pose(0, 0, 1, 500)}, 0.1);
    CHECK_THROWS_AS(zhang_closed_form(s.board, s.obs), NumericalError);
    CHECK_THROWS_WITH(zhang_closed_form(s.board, s.obs),
                      Catch::Contains("parallel to the image plane: img0.png, img1.png, img2.png, img3.png"));
  }
  SECTION("a view with too few corners") {
    auto s = pinhole_views(test::synthetic_poses(4, 1));
    for (size_t i = 3; i < s.obs.views[2].weights.size(); ++i) s.obs.views[2].weights[i] = 0;
    CHECK_THROWS_WITH(zhang_closed_form(s.board, s.obs), Catch::Contains("img2.png has 3 corners"));
  }
}

TEST_CASE("calibrate refuses views that do not determine the camera, on its uncertainty", "[zhang]") {
  // Two of three boards parallel: at 0.1 px noise the closed form names them; at 1 px the
  // noise hides the parallelism from it, and the refinement ended at fy = 6600, cx = -2344
  // with RMS 1.4 px. The covariance of the final least squares catches it.
  const auto s = pinhole_views({pose(0.3, 0.1, 0, 600), pose(0.3, 0.1, 0, 750), pose(-0.2, 0.35, 0.1, 600)}, 1.0);
  CalibrateOptions o;
  o.method = "zhang";
  CHECK_THROWS_WITH(calibrate(s.board, s.obs, {640, 480}, o), Catch::Contains("the views do not determine the camera"));
  // five well-spread views at the same noise: accepted, with sigmas of a few pixels
  const auto good = pinhole_views(test::synthetic_poses(5, 1), 1.0);
  const Calibration c = calibrate(good.board, good.obs, {640, 480}, o);
  REQUIRE(c.sigma_fxfycxcy);
  CHECK((*c.sigma_fxfycxcy)[0] < 10);
  CHECK(std::abs(c.camera.K(0, 0) - 800) < 5 * (*c.sigma_fxfycxcy)[0] + 1);
}

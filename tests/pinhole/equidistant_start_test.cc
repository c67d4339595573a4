// The fisheye start: on noise-free corners of a Kannala-Brandt lens with boards far off the axis
// (one partly out of frame) it recovers K, k1..k4 and the poses, where Zhang's pin-hole closed
// form on the same corners is off by many pixels.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/camera/double_sphere.h"
#include "core/camera/kannala_brandt.h"
#include "core/pinhole/equidistant_start.h"
#include "core/pinhole/zhang.h"

using namespace decal;

TEST_CASE("equidistant start: recovers a Kannala-Brandt camera from fisheye corners", "[pinhole][kannala-brandt]") {
  const cv::Size size(1280, 800);
  const cv::Matx33d K(420, 0, 630, 0, 421, 395, 0, 0, 1);
  KannalaBrandtModel lens;
  lens.set_params({-0.0015, -0.0033, 0.006, -0.0037});
  const Board board = make_uniform_board(10, 7, 30, "mm");
  Observations obs;
  obs.width = 10;
  obs.height = 7;
  int v = 0;
  for (double ax : {-0.6, 0.0, 0.6})
    for (double ay : {-0.3, 0.4}) {
      View view;
      view.name = "v" + std::to_string(v++);
      // boards turned towards the camera, off the axis by up to ~75 degrees, 150-250 mm away
      const cv::Vec3d rvec(0.5 * ay + 0.2, -0.5 * ax, 0.1 * v);
      const cv::Vec3d centre(400 * std::tan(ax * 1.9), 300 * std::tan(ay * 1.9), 180 + 15 * v);
      cv::Matx33d R;
      cv::Rodrigues(rvec, R);
      const cv::Vec3d tvec = centre - R * cv::Vec3d(135, 90, 0);
      for (const auto& p : board.points) {
        const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + tvec;
        const auto xd = lens.distort({X[0] / X[2], X[1] / X[2]});
        const cv::Point2d q(K(0, 0) * xd->x + K(0, 2), K(1, 1) * xd->y + K(1, 2));
        const bool inside = X[2] > 0 && q.x >= 0 && q.y >= 0 && q.x < size.width && q.y < size.height;
        view.points.push_back(q);
        view.weights.push_back(inside ? 1.0 : 0.0);
      }
      obs.views.push_back(view);
    }
  KannalaBrandtModel model;
  const ZhangInit init = equidistant_start(board, obs, size, model);
  CHECK(std::abs(init.K(0, 0) - K(0, 0)) < 0.05);
  CHECK(std::abs(init.K(1, 1) - K(1, 1)) < 0.05);
  CHECK(std::abs(init.K(0, 2) - K(0, 2)) < 0.05);
  CHECK(std::abs(init.K(1, 2) - K(1, 2)) < 0.05);
  CHECK(std::abs(model.params()[0] - lens.params()[0]) < 1e-3);
  // the pin-hole closed form on these corners is far off (or fails)
  try {
    const ZhangInit z = zhang_closed_form(board, obs);
    CHECK(std::abs(z.K(0, 0) - K(0, 0)) > 5);
  } catch (const std::exception&) {
    SUCCEED("closed form failed");
  }
}

TEST_CASE("equidistant start: a double-sphere lens past 90 degrees, its law fitted with the focal scale",
          "[pinhole][double-sphere]") {
  // xi = -0.2: the axis slope is 1 / (1 + xi), so the equidistant f is not the lens's fx; the
  // law fit's focal scale finds it (xi = 0 would be the fits' saddle)
  const cv::Size size(1280, 800);
  const cv::Matx33d K(300, 0, 630, 0, 301, 395, 0, 0, 1);
  DoubleSphereModel lens;
  lens.set_params({-0.2, 0.589});
  const Board board = make_uniform_board(10, 7, 30, "mm");
  Observations obs;
  obs.width = 10;
  obs.height = 7;
  int v = 0;
  double widest = 0;
  for (double ax : {-0.8, -0.3, 0.3, 0.8})
    for (double ay : {-0.5, 0.5}) {
      View view;
      view.name = "v" + std::to_string(v++);
      // boards off the axis by up to ~110 degrees (behind the image plane), turned towards the camera
      const double t = std::hypot(ax, ay) * 1.8, phi = std::atan2(ay, ax);
      const cv::Vec3d centre = 250.0 * cv::Vec3d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
      const cv::Vec3d rvec(-0.9 * ay, 0.9 * ax, 0.1 * v);
      cv::Matx33d R;
      cv::Rodrigues(rvec, R);
      const cv::Vec3d tvec = centre - R * cv::Vec3d(135, 90, 0);
      for (const auto& p : board.points) {
        const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + tvec;
        const auto m = lens.project_ray(X);
        const cv::Point2d q = m ? cv::Point2d(K(0, 0) * m->x + K(0, 2), K(1, 1) * m->y + K(1, 2)) : cv::Point2d(-1, -1);
        const bool inside = m && q.x >= 0 && q.y >= 0 && q.x < size.width && q.y < size.height;
        if (inside) widest = std::max(widest, std::atan2(std::hypot(X[0], X[1]), X[2]));
        view.points.push_back(q);
        view.weights.push_back(inside ? 1.0 : 0.0);
      }
      obs.views.push_back(view);
    }
  REQUIRE(widest > 100 * M_PI / 180);
  DoubleSphereModel model;
  const ZhangInit init = equidistant_start(board, obs, size, model);
  CHECK(std::abs(init.K(0, 0) - K(0, 0)) < 0.5);
  CHECK(std::abs(init.K(1, 1) - K(1, 1)) < 0.5);
  CHECK(std::abs(init.K(0, 2) - K(0, 2)) < 0.2);
  CHECK(std::abs(init.K(1, 2) - K(1, 2)) < 0.2);
  CHECK(std::abs(model.params()[0] - -0.2) < 2e-3);
  CHECK(std::abs(model.params()[1] - 0.589) < 2e-3);
}

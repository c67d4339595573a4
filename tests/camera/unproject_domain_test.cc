// The camera's inverse reaches as far as its projection: every pixel a ray projects to
// unprojects, and pixel -> ray -> pixel is the identity, for every model of the registry, out
// to the edge of its domain (the fold of its radial map, or past 90 degrees off the axis for
// the models that see there). And a kannala-brandt lens whose law folds at 95 degrees, as a
// fit of a lens seen to ~95 degrees does: its unprojection inverts its projection to 1e-9 up
// to the fold.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "core/camera/camera.h"
#include "core/camera/division.h"
#include "core/camera/kannala_brandt.h"
#include "core/camera/rational.h"
#include "core/camera/registry.h"
#include "support/example_models.h"

using namespace decal;

namespace {

// pixel -> ray -> pixel: the iterated directions stop at 1e-12 relative (division, opencv8),
// i.e. about 1e-9 of the 800 px focal length below.
constexpr double kPixelTripPx = 1e-7;
// kannala-brandt: its inverse is solved to the rounding of theta_d
constexpr double kKbPixelTripPx = 1e-9;
constexpr double kKbAngleTrip = 1e-9;
constexpr double kFarPx = 20 * 800;

struct Case {
  std::string name;
  DistortionModel::Domain domain;
  std::vector<double> params;
  cv::Point2d centre;
};

std::vector<Case> cases() {
  const auto P = DistortionModel::Domain::Pixel;
  const auto N = DistortionModel::Domain::Normalized;
  const double fold = 95 * M_PI / 180;
  return {
      {"division", P, {-0.3, 0.05}, {300, 250}},
      {"division", P, {-0.2, 0.03, -0.01}, {330, 230}},
      {"rational", P, decal::testing::example_rational().params(), {300, 260}},
      {"poly-r2", N, {-0.2}, {0, 0}},
      {"poly-r2-r4", N, {-0.25, 0.1}, {0, 0}},
      {"poly-r-r2", N, {-0.02, -0.15}, {0, 0}},
      {"opencv8", N, {-0.28, 0.09, 0.0012, -0.0007, -0.012, 0.05, 0.01, 0.002}, {0, 0}},
      {"kannala-brandt", N, {-0.02, 0.01, -0.004, 0.0005}, {0, 0}},
      {"kannala-brandt", N, {-1 / (3 * fold * fold), 0, 0, 0}, {0, 0}},
      {"kannala-brandt-prism", N, {-0.02, 0.01, -0.004, 0.0005, 0.002, -0.001, 0.003, -0.0005, -0.002, 0.0004}, {0, 0}},
      {"double-sphere", N, {-0.2, 0.6}, {0, 0}},
      {"double-sphere", N, {0.3, 0.4}, {0, 0}},
      {"eucm", N, {0.6, 1.1}, {0, 0}},
      {"eucm", N, {0.4, 0.8}, {0, 0}},
  };
}

Camera camera_of(const Case& c) {
  Camera cam;
  cam.K = cv::Matx33d(800, 1.5, 320, 0, 808, 240, 0, 0, 1);
  cam.distortion = make_distortion_model(c.name, c.params, c.domain, c.centre);
  cam.image_width = 640;
  cam.image_height = 480;
  return cam;
}

}  // namespace

TEST_CASE("every model: each pixel a ray projects to unprojects, pixel -> ray -> pixel is the identity", "[camera][rays]") {
  std::vector<std::string> covered;
  for (const Case& c : cases()) {
    INFO("model " << c.name << " params " << c.params.size());
    covered.push_back(c.name);
    const Camera cam = camera_of(c);
    int projected = 0, past_90 = 0;
    double worst = 0;
    // rays from the axis to 179 degrees on 8 azimuths; the last projected ones are the domain's edge
    const cv::Point2d axis = *cam.project(cv::Point3d(0, 0, 1));
    for (int a = 0; a < 8; ++a) {
      const double phi = 2 * M_PI * (a + 0.3) / 8;
      double last_radius = 0;
      for (int i = 0; i <= 895; ++i) {
        const double t = i * M_PI / 900;
        const cv::Point3d X(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
        const auto q = cam.project(X);
        // past 20 focal lengths from the image no pixel is seen (poly-r2-r4 reaches 1e15 px)
        if (!q || cv::norm(*q - cv::Point2d(320, 240)) > kFarPx) break;
        // past the fold of the projection (opencv8 projects on, folded back, where its
        // denominator stays positive) a pixel has its inverse on the near side or none
        const double radius = cv::norm(*q - axis);
        if (radius < last_radius) break;
        last_radius = radius;
        ++projected;
        if (!(X.z > 0)) ++past_90;
        INFO("theta " << t * 180 / M_PI << " deg, pixel " << *q);
        const auto ray = cam.unproject(*q);
        REQUIRE(ray);
        const auto back = cam.project(cv::Point3d((*ray)[0], (*ray)[1], (*ray)[2]));
        REQUIRE(back);
        worst = std::max(worst, cv::norm(*back - *q));
      }
    }
    CHECK(worst < kPixelTripPx);
    CHECK(projected >= 8 * 50);  // at least 10 degrees on every azimuth
    if (cam.distortion->sees_past_90()) CHECK(past_90 > 0);
  }
  // a model added to the registry is added here
  for (const auto& info : model_registry())
    CHECK(std::find(covered.begin(), covered.end(), info.name) != covered.end());
}

TEST_CASE("kannala-brandt folding at 95 degrees: every pixel to the fold unprojects, to 1e-9", "[camera][rays]") {
  const double fold = 95 * M_PI / 180;
  // theta_d = theta (1 - theta^2 / (3 fold^2)): d theta_d / d theta = 1 - theta^2 / fold^2
  KannalaBrandtModel kb;
  kb.set_params({-1 / (3 * fold * fold), 0, 0, 0});
  REQUIRE(kb.theta_max() == Approx(fold).epsilon(1e-12));
  Camera cam;
  cam.K = cv::Matx33d(600, 0, 640, 0, 600, 512, 0, 0, 1);
  cam.distortion = kb.clone();
  double worst_px = 0, worst_angle = 0;
  const int n = 20000;
  for (int i = 1; i < n; ++i) {
    const double t = fold * i / n;
    const cv::Point3d X(std::sin(t) * 0.6, std::sin(t) * -0.8, std::cos(t));
    const auto q = cam.project(X);
    REQUIRE(q);
    INFO("theta " << t * 180 / M_PI << " deg");
    const auto ray = cam.unproject(*q);
    REQUIRE(ray);
    const auto back = cam.project(cv::Point3d((*ray)[0], (*ray)[1], (*ray)[2]));
    REQUIRE(back);
    worst_px = std::max(worst_px, cv::norm(*back - *q));
    // the angle is well defined where theta_d still rises (dtheta_d/dtheta >= 1e-3)
    if (kb.d_theta_d(t) >= 1e-3) worst_angle = std::max(worst_angle, std::abs(std::acos((*ray)[2]) - t));
  }
  CHECK(worst_px < kKbPixelTripPx);
  CHECK(worst_angle < kKbAngleTrip);
  // past the fold's radius nothing unprojects
  const double rho_fold = kb.theta_d(fold);
  CHECK_FALSE(cam.unproject({640 + 600 * rho_fold * 1.0001, 512}));
}

TEST_CASE("division and rational: each pixel of the valid disc that has a ray projects back from it", "[camera][rays]") {
  for (const Case& c : cases()) {
    if (c.domain != DistortionModel::Domain::Pixel) continue;
    INFO("model " << c.name);
    const Camera cam = camera_of(c);
    const auto* division = dynamic_cast<const DivisionModel*>(cam.distortion.get());
    const auto* rational = dynamic_cast<const RationalModel*>(cam.distortion.get());
    REQUIRE((division || rational));
    const double valid = division ? division->valid_radius() : rational->valid_radius();
    REQUIRE(std::isfinite(valid));
    int rays = 0;
    // rings at 0.9, 0.99 and 0.999 of the disc's radius, 32 azimuths: the rays reach near 90
    // degrees there (the pixels past it, where the pin-hole plane ends, have none)
    for (double frac : {0.9, 0.99, 0.999})
      for (int a = 0; a < 32; ++a) {
        const double phi = 2 * M_PI * a / 32;
        const cv::Point2d q = c.centre + valid * frac * cv::Point2d(std::cos(phi), std::sin(phi));
        const auto ray = cam.unproject(q);
        if (!ray) continue;
        ++rays;
        INFO("pixel " << q << " ray " << *ray);
        const auto back = cam.project(cv::Point3d((*ray)[0], (*ray)[1], (*ray)[2]));
        REQUIRE(back);
        CHECK(cv::norm(*back - q) < 1e-6);
      }
    CHECK(rays >= 80);
  }
}

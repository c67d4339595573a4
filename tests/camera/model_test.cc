// One test for every model of the registry (as basalt's test_camera does for its models):
// distort -> undistort round trips, the analytic Jacobians against central differences,
// the valid domain (a model either maps a point back exactly or refuses it), and the whole
// camera (core/camera/camera.h: K with the model) on rays, in front of the camera and, for the
// models that see there, at and past 90 degrees. A model added to the registry without test
// parameters here fails the first test case.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>

#include "core/calibrate/method_policy.h"
#include "core/camera/camera.h"
#include "core/camera/model.h"
#include "core/camera/registry.h"
#include "support/differences.h"
#include "support/example_models.h"

using namespace decal;
using decal::testing::central_difference;

namespace {

constexpr double kPixelScale = 800.0;  // a focal length: pixel-domain radii of up to 0.5 of it
// The refusal test's grid (33 x 33 points out to 4 focal lengths): the narrowest valid region
// of the test parameters (poly-r2, |x| < 1.29) holds about 90 of them.
constexpr int kMinAcceptedPoints = 20;

struct TestCase {
  DistortionModel::Domain domain;
  std::vector<double> params;
  cv::Point2d centre;
};

// Parameters with every coefficient non-trivial, per model and domain its methods use.
std::map<std::string, std::vector<TestCase>> test_cases() {
  const auto P = DistortionModel::Domain::Pixel;
  const auto N = DistortionModel::Domain::Normalized;
  const double s = kPixelScale;
  return {
      {"division", {{P, {-0.3, 0.05}, {300, 250}}, {P, {-0.2, 0.03, -0.01}, {330, 230}}}},
      {"rational", {{P, decal::testing::example_rational().params(), {300, 260}}}},
      {"poly-r2", {{N, {-0.2}, {0, 0}}, {P, {-0.2 / (s * s)}, {310, 250}}}},
      {"poly-r2-r4", {{N, {-0.25, 0.1}, {0, 0}}, {P, {-0.25 / (s * s), 0.1 / (s * s * s * s)}, {310, 250}}}},
      {"poly-r-r2", {{N, {-0.02, -0.15}, {0, 0}}, {P, {-0.02 / s, -0.15 / (s * s)}, {310, 250}}}},
      {"opencv8", {{N, {-0.28, 0.09, 0.0012, -0.0007, -0.012, 0.05, 0.01, 0.002}, {0, 0}}}},
      {"kannala-brandt", {{N, {-0.02, 0.01, -0.004, 0.0005}, {0, 0}}}},
      {"kannala-brandt-prism", {{N, {-0.02, 0.01, -0.004, 0.0005, 0.0012, -0.0007, 0.002, -0.0005, -0.0015, 0.0004}, {0, 0}}}},
      {"double-sphere", {{N, {-0.2, 0.6}, {0, 0}}, {N, {0.3, 0.4}, {0, 0}}}},
      {"eucm", {{N, {0.6, 1.1}, {0, 0}}, {N, {0.4, 0.8}, {0, 0}}}},
  };
}

std::unique_ptr<DistortionModel> build(const std::string& name, const TestCase& t) {
  return make_distortion_model(name, t.params, t.domain, t.centre);
}

double scale_of(const TestCase& t) { return t.domain == DistortionModel::Domain::Pixel ? kPixelScale : 1.0; }

Eigen::Vector2d vec(const std::optional<cv::Point2d>& p) { return {p->x, p->y}; }

}  // namespace

TEST_CASE("every registered model has test parameters for each domain its methods use", "[camera]") {
  const auto cases = test_cases();
  for (const auto& info : model_registry()) {
    INFO("model " << info.name);
    REQUIRE(cases.count(info.name) == 1);
    for (Method m : method_policy(info.name).methods) {
      bool covered = false;
      for (const auto& t : cases.at(info.name)) covered |= t.domain == method_domain(m);
      CHECK(covered);
    }
  }
}

TEST_CASE("every model: distort and undistort are inverse over its working region", "[camera]") {
  for (const auto& [name, list] : test_cases())
    for (const auto& t : list) {
      INFO("model " << name << " domain " << to_string(t.domain));
      const auto m = build(name, t);
      const double s = scale_of(t);
      double worst = 0;
      for (double y = -0.4; y <= 0.4; y += 0.05)
        for (double x = -0.5; x <= 0.5; x += 0.05) {
          const cv::Point2d ideal = t.centre + cv::Point2d(x, y) * s;
          const auto d = m->distort(ideal);
          REQUIRE(d);
          const auto back = m->undistort(*d);
          REQUIRE(back);
          worst = std::max(worst, cv::norm(*back - ideal) / s);
        }
      CHECK(worst < 1e-11);
    }
}

TEST_CASE("every model: analytic Jacobians of distort match central differences", "[camera]") {
  std::uniform_real_distribution<double> U(-0.45, 0.45);
  for (const auto& [name, list] : test_cases()) {
    std::mt19937 rng(11);  // per model: a model added to the table moves no other model's points
    for (const auto& t : list) {
      INFO("model " << name << " domain " << to_string(t.domain));
      const auto m = build(name, t);
      const DistortionModel* diff = m.get();
      const double s = scale_of(t);
      const size_t np = t.params.size();
      // the models one step either side of each parameter (a step relative to each coefficient's
      // size, as the coefficients span 12 decades), built once: some models' set_params scan
      // their valid domain
      std::vector<double> steps(np);
      std::vector<std::pair<std::unique_ptr<DistortionModel>, std::unique_ptr<DistortionModel>>> moved(np);
      for (size_t i = 0; i < np; ++i) {
        steps[i] = 1e-6 * std::max(std::abs(t.params[i]), 1e-3 / std::pow(s, 2));
        std::vector<double> xp = t.params, xm = t.params;
        xp[i] += steps[i];
        xm[i] -= steps[i];
        moved[i] = {make_distortion_model(name, xp, t.domain, t.centre), make_distortion_model(name, xm, t.domain, t.centre)};
      }
      for (int k = 0; k < 10; ++k) {
        const cv::Point2d in = t.centre + cv::Point2d(U(rng), U(rng)) * s;
        Eigen::Matrix2d J_in, J_c;
        Matrix2Xd J_p;
        REQUIRE(diff->distort_with_jacobians(in, &J_in, &J_p, &J_c));
        auto f_in = [&](const Eigen::VectorXd& x) { return vec(m->distort({x[0], x[1]})); };
        const Eigen::MatrixXd n_in = central_difference(f_in, Eigen::Vector2d(in.x, in.y), 2, 1e-6 * s);
        CHECK((n_in - J_in).norm() < 1e-6 * J_in.norm());
        Eigen::MatrixXd n_p(2, np);
        for (size_t i = 0; i < np; ++i)
          n_p.col(i) = (vec(moved[i].first->distort(in)) - vec(moved[i].second->distort(in))) / (2 * steps[i]);
        for (size_t i = 0; i < np; ++i) {
          INFO("parameter " << m->param_names()[i]);
          CHECK((n_p.col(i) - J_p.col(i)).norm() <= 1e-5 * (J_p.col(i).norm() + 0.1 * J_p.norm()) + 1e-9 * s);
        }
        if (m->has_centre()) {
          auto f_c = [&](const Eigen::VectorXd& x) {
            return vec(make_distortion_model(name, t.params, t.domain, {x[0], x[1]})->distort(in));
          };
          const Eigen::MatrixXd n_c = central_difference(f_c, Eigen::Vector2d(t.centre.x, t.centre.y), 2, 1e-6 * s);
          CHECK((n_c - J_c).norm() < 1e-6 * std::max(1.0, J_c.norm()));
        }
      }
    }
  }
}

TEST_CASE("every model: outside its valid domain it refuses, never answers wrongly", "[camera]") {
  for (const auto& [name, list] : test_cases())
    for (const auto& t : list) {
      INFO("model " << name << " domain " << to_string(t.domain));
      const auto m = build(name, t);
      const double s = scale_of(t);
      CHECK_FALSE(m->undistort({std::nan(""), t.centre.y}));
      CHECK_FALSE(m->distort({t.centre.x, std::nan("")}));
      // out to 4 focal lengths: every answer given must be exact
      int refused = 0;
      for (double y = -4; y <= 4; y += 0.25)
        for (double x = -4; x <= 4; x += 0.25) {
          const cv::Point2d q = t.centre + cv::Point2d(x, y) * s;
          const auto u = m->undistort(q);
          if (!u) {
            ++refused;
            continue;
          }
          const auto d = m->distort(*u);
          REQUIRE(d);
          CHECK(cv::norm(*d - q) < 1e-8 * s * std::max(1.0, std::hypot(x, y)));
        }
      // a model that refuses (nearly) every point would pass the check above vacuously
      INFO(refused << " of 1089 points refused");
      CHECK(1089 - refused >= kMinAcceptedPoints);
    }
}

namespace {

// The camera tests: K with skew, principal point off the distortion centre.
Camera camera_for(const std::string& name, const TestCase& t) {
  Camera c;
  c.K = cv::Matx33d(kPixelScale, 1.5, 320, 0, kPixelScale * 1.01, 240, 0, 0, 1);
  c.distortion = build(name, t);
  c.image_width = 640;
  c.image_height = 480;
  return c;
}

// The camera with parameter i of the vector fx fy cx cy skew | k.. | c_x c_y moved by h.
Camera moved_camera(const std::string& name, const TestCase& t, int i, double h) {
  Camera c = camera_for(name, t);
  const int np = static_cast<int>(t.params.size());
  const int kidx[5][2] = {{0, 0}, {1, 1}, {0, 2}, {1, 2}, {0, 1}};
  if (i < 5) {
    c.K(kidx[i][0], kidx[i][1]) += h;
  } else if (i < 5 + np) {
    std::vector<double> p = t.params;
    p[i - 5] += h;
    c.distortion = make_distortion_model(name, p, t.domain, t.centre);
  } else {
    const cv::Point2d d(i == 5 + np ? h : 0, i == 5 + np + 1 ? h : 0);
    c.distortion = make_distortion_model(name, t.params, t.domain, t.centre + d);
  }
  return c;
}

// Rays in front of the camera over the working region, then (for models on rays) from 90 to
// 120 degrees off the axis; the caller skips those outside the model's domain.
std::vector<Eigen::Vector3d> test_rays(bool past_90) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.4, 0.4), L(0.5, 3.0), A(0, 2 * M_PI), T(M_PI / 2, M_PI * 2 / 3);
  std::vector<Eigen::Vector3d> rays;
  for (int k = 0; k < 12; ++k) rays.push_back(L(rng) * Eigen::Vector3d(U(rng), U(rng), 1.0));
  if (past_90)
    for (int k = 0; k < 12; ++k) {
      const double theta = k == 0 ? M_PI / 2 : T(rng), phi = A(rng);
      rays.push_back(L(rng) * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                              std::cos(theta)));
    }
  return rays;
}

Eigen::Vector2d pixel(const std::optional<cv::Point2d>& q) { return {q->x, q->y}; }

// Central differences of the pixel: relative step for the ray, per-parameter steps scaled to
// each parameter (the coefficients span 12 decades).
constexpr double kRayStep = 1e-6;
// Parameter steps relative to each parameter: larger than the ray's, since the pixel's round-off
// (~1e-13 px) over a step of the tiny pixel-domain coefficients would swamp the difference.
constexpr double kParamStep = 1e-4;
// |analytic - numeric| bound, relative to the Jacobian's size (and a floor in pixels for
// columns near zero): the differences' truncation and round-off, and the iterative models'
// inverse (rational: 1e-10 px) divided by the step.
constexpr double kRayJacobianTolerance = 1e-6;
constexpr double kParamJacobianTolerance = 1e-5;
constexpr double kJacobianFloorPx = 1e-6;
// project -> unproject: angle between the ray and the one found back (rad).
constexpr double kRoundTripTolerance = 1e-9;
// The two evaluations of the same map (with and without Jacobians), in pixels.
constexpr double kPathAgreementPx = 1e-8;

}  // namespace

TEST_CASE("every model: the camera's ray Jacobians match central differences, project and unproject invert", "[camera]") {
  for (const auto& [name, list] : test_cases())
    for (const auto& t : list) {
      INFO("model " << name << " domain " << to_string(t.domain));
      const Camera cam = camera_for(name, t);
      const bool past_90 = cam.distortion->sees_past_90();
      const int np = static_cast<int>(t.params.size());
      const int n = 5 + np + 2;
      REQUIRE(cam.num_params() == n);
      // the moved cameras, built once (some models scan their valid domain in set_params)
      std::vector<double> steps(n);
      std::vector<std::pair<Camera, Camera>> moved(n);
      for (int i = 0; i < n; ++i) {
        const bool centre = i >= 5 + np;
        if (centre && !cam.distortion->has_centre()) continue;
        steps[i] = i < 5 ? kParamStep * kPixelScale : centre ? kParamStep * scale_of(t)
                                 : kParamStep * std::max(std::abs(t.params[i - 5]), 1e-3 / std::pow(scale_of(t), 2));
        moved[i] = {moved_camera(name, t, i, steps[i]), moved_camera(name, t, i, -steps[i])};
      }
      int accepted = 0, accepted_past_90 = 0;
      for (const Eigen::Vector3d& X : test_rays(past_90)) {
        INFO("ray " << X.transpose());
        Eigen::Matrix<double, 2, 3> J_ray;
        CameraParamsJacobian J_p;
        const auto q = cam.project(X, &J_ray, &J_p);
        if (!q) {
          CHECK_FALSE(X[2] > 0);  // every ray in front is in the test parameters' working region
          continue;
        }
        ++accepted;
        if (!(X[2] > 0)) ++accepted_past_90;
        // the value-only evaluation is the same map
        const auto q_plain = cam.project(cv::Point3d(X[0], X[1], X[2]));
        REQUIRE(q_plain);
        CHECK(cv::norm(*q_plain - *q) < kPathAgreementPx);
        // d pixel / d ray
        const double h = kRayStep * X.norm();
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d a = X, b = X;
          a[k] += h;
          b[k] -= h;
          const auto qa = cam.project(a, nullptr, nullptr), qb = cam.project(b, nullptr, nullptr);
          REQUIRE(qa);
          REQUIRE(qb);
          const Eigen::Vector2d num = (pixel(qa) - pixel(qb)) / (2 * h);
          CHECK((num - J_ray.col(k)).norm() <= kRayJacobianTolerance * J_ray.norm() + kJacobianFloorPx);
        }
        // d pixel / d (fx fy cx cy skew | k.. | c)
        REQUIRE(J_p.cols() == n);
        for (int i = 0; i < n; ++i) {
          INFO("parameter " << i);
          if (steps[i] == 0) {  // a centre the model has not
            CHECK(J_p.col(i).norm() == 0.0);
            continue;
          }
          const auto qa = moved[i].first.project(X, nullptr, nullptr), qb = moved[i].second.project(X, nullptr, nullptr);
          REQUIRE(qa);
          REQUIRE(qb);
          const Eigen::Vector2d num = (pixel(qa) - pixel(qb)) / (2 * steps[i]);
          CHECK((num - J_p.col(i)).norm() <=
                kParamJacobianTolerance * (J_p.col(i).norm() + 0.1 * J_p.norm()) + kJacobianFloorPx);
        }
        // project -> unproject
        const auto back = cam.unproject(*q);
        REQUIRE(back);
        const cv::Vec3d u = cv::normalize(cv::Vec3d(X[0], X[1], X[2]));
        CHECK(cv::norm(*back - u) < kRoundTripTolerance);
      }
      CHECK(accepted >= 12);  // every ray in front of the camera
      if (past_90) CHECK(accepted_past_90 > 0);
    }
}

TEST_CASE("a pin-hole camera: the Jacobians of q = K X/Z", "[camera]") {
  Camera cam;
  cam.K = cv::Matx33d(700, 2.0, 330, 0, 690, 250, 0, 0, 1);
  const Eigen::Vector3d X(0.3, -0.2, 1.7);
  Eigen::Matrix<double, 2, 3> J_ray;
  CameraParamsJacobian J_p;
  const auto q = cam.project(X, &J_ray, &J_p);
  REQUIRE(q);
  const double x = X[0] / X[2], y = X[1] / X[2];
  CHECK(q->x == Approx(700 * x + 2.0 * y + 330).epsilon(1e-14));
  CHECK(q->y == Approx(690 * y + 250).epsilon(1e-14));
  REQUIRE(J_p.cols() == 7);
  CHECK(J_p(0, 0) == Approx(x));
  CHECK(J_p(1, 1) == Approx(y));
  CHECK(J_p(0, 4) == Approx(y));
  CHECK(J_ray(0, 0) == Approx(700 / X[2]));
  CHECK(J_ray(1, 2) == Approx(-690 * X[1] / (X[2] * X[2])));
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.1, 0.1, -1.0), nullptr, nullptr));
  const auto back = cam.unproject(*q);
  REQUIRE(back);
  CHECK(cv::norm(*back - cv::normalize(cv::Vec3d(X[0], X[1], X[2]))) < kRoundTripTolerance);
}

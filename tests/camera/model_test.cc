// One test for every model of the registry (as basalt's test_camera does for its models):
// distort -> undistort round trips, the analytic Jacobians against central differences,
// and the valid domain (a model either maps a point back exactly or refuses it). A model
// added to the registry without test parameters here fails the first test case.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>

#include "core/camera/differentiable.h"
#include "core/camera/registry.h"
#include "support/differences.h"
#include "support/example_models.h"

using namespace decal;
using decal::testing::central_difference;

namespace {

constexpr double kPixelScale = 800.0;  // a focal length: pixel-domain radii of up to 0.5 of it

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
    for (Method m : info.methods) {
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
      const auto* diff = dynamic_cast<const DifferentiableDistortion*>(m.get());
      REQUIRE(diff);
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
      INFO(refused << " of 1089 points refused");
      SUCCEED();
    }
}

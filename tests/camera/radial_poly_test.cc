// Radial polynomial models: exact distort, inverse (analytic for poly-r-r2, Newton for the
// others), valid domain, analytic Jacobians against central differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/camera/radial_poly.h"
#include "core/camera/registry.h"

using namespace decal;

namespace {
// Table II, model #3 (poly-r-r2) and #1 (poly-r2-r4) and K of #3 for the whole-image sweep.
const std::vector<double> kRR2 = {-0.0215, -0.1565};
const std::vector<double> kR2R4 = {-0.2286, 0.1903};
const cv::Matx33d kK(833.6623, 0.2074, 303.9771, 0, 833.6982, 206.5520, 0, 0, 1);

cv::Point2d to_pixel(const cv::Point2d& x) {
  return {kK(0, 0) * x.x + kK(0, 1) * x.y + kK(0, 2), kK(1, 1) * x.y + kK(1, 2)};
}
}  // namespace

TEST_CASE("Ma-Chen-Moore cubic formula solves r + k1 r^2 + k2 r^3 = rd", "[zhang]") {
  // Against roots known by construction, for both signs of k1 and k2 and tiny k2.
  for (double k1 : {-0.3, -0.0215, 0.0, 0.05, 0.2})
    for (double k2 : {-0.1565, -0.01, -1e-7, 0.0, 1e-9, 0.03, 0.4})
      for (double r : {0.0, 1e-6, 0.01, 0.3, 0.7, 1.0}) {
        PolyRR2Model m;
        m.set_params({k1, k2});
        if (!(r < m.max_ideal_radius())) continue;
        const double rd = r + k1 * r * r + k2 * r * r * r;
        const auto got = solve_ma_chen_moore_cubic(rd, k1, k2, m.max_ideal_radius());
        INFO("k1 " << k1 << " k2 " << k2 << " r " << r);
        REQUIRE(got);
        CHECK(*got == Approx(r).margin(1e-14));
      }
}

TEST_CASE("poly-r-r2 analytic undistort round-trips over the whole image", "[zhang]") {
  // Every pixel of the 640x480 imager of Table II (#3), on a 2-px grid including the
  // principal point and the corners: undistort(q) -> distort -> back within 1e-9 px, and the
  // analytic inverse equals the Newton solution.
  PolyRR2Model m;
  m.set_params(kRR2);
  double worst_px = 0, worst_vs_newton = 0;
  int refused = 0;  // counted, not asserted per pixel (keeps the test fast under ASan)
  const cv::Matx33d Ki = kK.inv();
  for (double v = 0; v <= 479; v += 2)
    for (double u = 0; u <= 639; u += 2) {
      const cv::Vec3d xd = Ki * cv::Vec3d(u, v, 1);
      const cv::Point2d pd(xd[0], xd[1]);
      const auto x = m.undistort(pd);
      const auto back = x ? m.distort(*x) : std::nullopt;
      const auto rn = m.undistort_radius_newton(std::hypot(pd.x, pd.y));
      if (!back || !rn) {
        ++refused;
        continue;
      }
      worst_px = std::max(worst_px, cv::norm(to_pixel(*back) - cv::Point2d(u, v)));
      worst_vs_newton = std::max(worst_vs_newton, 834.0 * std::abs(*rn - std::hypot(x->x, x->y)));
    }
  CHECK(refused == 0);
  INFO("worst round trip " << worst_px << " px, worst analytic vs Newton " << worst_vs_newton << " px");
  CHECK(worst_px < 1e-9);
  CHECK(worst_vs_newton < 1e-9);
}

TEST_CASE("poly-r-r2 analytic inverse in the Pixel domain about a centre", "[zhang]") {
  PolyRR2Model m;
  m.set_domain(DistortionModel::Domain::Pixel);
  m.set_centre({321.5, 238.25});
  m.set_params({-2.6e-5, -2.3e-7});  // kRR2 rescaled to pixels (f ~ 833)
  double worst = 0;
  for (double v = 0; v <= 479; v += 7)
    for (double u = 0; u <= 639; u += 7) {
      const auto x = m.undistort({u, v});
      REQUIRE(x);
      worst = std::max(worst, cv::norm(*m.distort(*x) - cv::Point2d(u, v)));
    }
  INFO(worst);
  CHECK(worst < 1e-9);
  CHECK(*m.undistort(m.centre()) == m.centre());
}

TEST_CASE("radial models: Newton inverse and round trips", "[zhang]") {
  for (const char* name : {"poly-r2", "poly-r2-r4", "poly-r-r2"}) {
    auto m = make_distortion_model(name);
    m->set_params(std::string(name) == "poly-r2" ? std::vector<double>{-0.1984} :
                  std::string(name) == "poly-r2-r4" ? kR2R4 : kRR2);
    for (double x = -0.6; x <= 0.6; x += 0.05)
      for (double y = -0.45; y <= 0.45; y += 0.05) {
        const auto d = m->distort({x, y});
        REQUIRE(d);
        const auto u = m->undistort(*d);
        REQUIRE(u);
        CHECK(std::abs(u->x - x) < 1e-12);
        CHECK(std::abs(u->y - y) < 1e-12);
      }
    CHECK(m->distort({0, 0}) == cv::Point2d(0, 0));
    CHECK(m->undistort({0, 0}) == cv::Point2d(0, 0));
  }
}

TEST_CASE("radial models refuse points outside the monotonic domain", "[zhang]") {
  PolyR2Model a;
  a.set_params({-0.3});
  // F'(r) = 1 - 0.9 r^2 -> r_max = 1/sqrt(0.9); F(r_max) = 2 r_max / 3
  const double rmax = 1.0 / std::sqrt(0.9);
  CHECK(a.max_ideal_radius() == Approx(rmax));
  CHECK(a.max_distorted_radius() == Approx(2.0 * rmax / 3.0));
  CHECK(a.distort({rmax * 0.999, 0}));
  CHECK_FALSE(a.distort({rmax * 1.001, 0}));
  CHECK_FALSE(a.undistort({0, 2.0 * rmax / 3.0 * 1.0001}));
  CHECK(a.undistort({0, 2.0 * rmax / 3.0 * 0.9999}));
  PolyRR2Model b;
  b.set_params(kRR2);  // 1 - 0.043 r - 0.4695 r^2 = 0
  const double rb = (-0.043 + std::sqrt(0.043 * 0.043 + 4 * 0.4695)) / (2 * 0.4695);
  CHECK(b.max_ideal_radius() == Approx(rb));
  CHECK_FALSE(b.distort({0, rb * 1.01}));
  CHECK_FALSE(b.undistort({b.max_distorted_radius() * 1.001, 0}));
  const auto near = b.undistort({b.max_distorted_radius() * 0.999, 0});
  REQUIRE(near);
  CHECK(near->x < rb);
  PolyR2R4Model c;
  c.set_params({0.1, 0.05});  // increasing everywhere
  CHECK(std::isinf(c.max_ideal_radius()));
  CHECK(c.undistort({50.0, 0}));
  CHECK_FALSE(c.undistort({std::nan(""), 0}));
}

TEST_CASE("radial models: analytic Jacobians match central differences", "[zhang]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  const double h = 1e-6;
  for (const char* name : {"poly-r2", "poly-r2-r4", "poly-r-r2"})
    for (auto domain : {DistortionModel::Domain::Normalized, DistortionModel::Domain::Pixel}) {
      auto m = make_distortion_model(name);
      auto* rp = dynamic_cast<RadialPolyModel*>(m.get());
      REQUIRE(rp);
      const bool pix = domain == DistortionModel::Domain::Pixel;
      const double scale = pix ? 300.0 : 1.0;  // pixel radii; coefficients rescaled
      std::vector<double> k = m->params().size() == 1 ? std::vector<double>{-0.2} :
                              std::string(name) == "poly-r-r2" ? kRR2 : kR2R4;
      for (size_t i = 0; i < k.size(); ++i) k[i] /= std::pow(scale, rp->exponents()[i]);
      m->set_params(k);
      m->set_domain(domain);
      m->set_centre(pix ? cv::Point2d(310, 250) : cv::Point2d(0.01, -0.02));
      for (int t = 0; t < 20; ++t) {
        const cv::Point2d x = m->centre() + cv::Point2d(U(rng), U(rng)) * scale;
        Eigen::Matrix2d Jx, Jc;
        Matrix2Xd Jk;
        REQUIRE(rp->distort_with_jacobians(x, &Jx, &Jk, &Jc));
        const double hx = h * scale;
        for (int c = 0; c < 2; ++c) {
          cv::Point2d dx(c == 0 ? hx : 0, c == 1 ? hx : 0);
          const cv::Point2d num = (*m->distort(x + dx) - *m->distort(x - dx)) / (2 * hx);
          CHECK(Jx(0, c) == Approx(num.x).margin(1e-8));
          CHECK(Jx(1, c) == Approx(num.y).margin(1e-8));
          auto mc = m->clone();
          mc->set_centre(m->centre() + dx);
          const auto plus = mc->distort(x);
          mc->set_centre(m->centre() - dx);
          const cv::Point2d numc = (*plus - *mc->distort(x)) / (2 * hx);
          CHECK(Jc(0, c) == Approx(numc.x).margin(1e-8));
          CHECK(Jc(1, c) == Approx(numc.y).margin(1e-8));
        }
        for (size_t i = 0; i < k.size(); ++i) {
          // distort is linear in k: a large step has no truncation error, less rounding
          const double hk = 1e-3 * std::max(std::abs(k[i]), 1e-12);
          auto mp = m->clone();
          auto kp = k, km = k;
          kp[i] += hk;
          km[i] -= hk;
          mp->set_params(kp);
          const cv::Point2d a = *mp->distort(x);
          mp->set_params(km);
          const cv::Point2d num = (a - *mp->distort(x)) / (2 * hk);
          CHECK(Jk(0, i) == Approx(num.x).epsilon(1e-6).margin(1e-9 * scale * std::pow(scale, rp->exponents()[i])));
          CHECK(Jk(1, i) == Approx(num.y).epsilon(1e-6).margin(1e-9 * scale * std::pow(scale, rp->exponents()[i])));
        }
      }
      // At the centre the poly-r-r2 Jacobian is the identity (the |u| u term has zero slope).
      Eigen::Matrix2d J0;
      rp->distort_with_jacobians(m->centre(), &J0, nullptr, nullptr);
      CHECK((J0 - Eigen::Matrix2d::Identity()).norm() < 1e-15);
    }
}

TEST_CASE("radial models register and rebuild from their names", "[zhang]") {
  const auto names = distortion_model_names();
  for (const char* n : {"poly-r2", "poly-r2-r4", "poly-r-r2", "opencv8"})
    CHECK(std::find(names.begin(), names.end(), n) != names.end());
  auto m = make_distortion_model("poly-r-r2", {0.1, -0.2}, DistortionModel::Domain::Pixel, {3, 4});
  CHECK(m->params() == std::vector<double>{0.1, -0.2});
  CHECK(m->param_names() == std::vector<std::string>{"k1", "k2"});
  CHECK(m->centre() == cv::Point2d(3, 4));
  CHECK(m->domain() == DistortionModel::Domain::Pixel);
}

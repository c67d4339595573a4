// The accuracy targets of the projective correction (docs/results.md, "Point correction") on `decal simulate` data (640x480,
// 11x15 board, 15 views, principal point and distortion centre at the image centre):
// corrected corners vs the simulator's ideal ones up to the gauge's similarity
// (core/sim/ideal_errors.h, incidence <= 65 deg), 3 seeds each (bench/correction_bench.cc
// `accuracy 5` has the full table). And the exact distort started near the answer.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/correction/projective.h"
#include "core/camera/division.h"
#include "core/sim/ideal_errors.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

double mean_sim_error(Lens lens, double f, double sigma) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  double sum = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SimulationSpec spec = default_spec(lens, f, 640, 480, board);
    spec.noise_px = sigma;
    spec.seed = seed;
    spec.n_images = 15;
    spec.n_test_images = 0;
    const Simulation sim = simulate(spec);
    const ProjectiveCorrection pc = correct_projective(board, observations_of(sim.train, board), {640, 480}, {});
    sum += ideal_errors(pc.corrected, sim, 65).sim;
  }
  return sum / 3;
}

}  // namespace

TEST_CASE("projective correction meets its targets: <= 1.5 sigma stereographic, <= 2 sigma fisheye",
          "[decoupled][accuracy]") {
  // measured (5 seeds, bench/correction_bench accuracy): 0.035 0.18 0.086 0.43 0.15 0.083 px
  CHECK(mean_sim_error(Lens::Stereographic, 750, 0.1) <= 0.15);
  CHECK(mean_sim_error(Lens::Stereographic, 750, 0.5) <= 0.75);
  CHECK(mean_sim_error(Lens::Stereographic, 250, 0.1) <= 0.15);
  CHECK(mean_sim_error(Lens::Stereographic, 250, 0.5) <= 0.75);
  CHECK(mean_sim_error(Lens::Equidistant, 200, 0.1) <= 0.2);
  CHECK(mean_sim_error(Lens::Equisolid, 320, 0.1) <= 0.2);
  CHECK(mean_sim_error(Lens::Stereographic, 250, 0.0) <= 0.05);
}

TEST_CASE("division distort started near the answer equals the bracketed distort, Jacobians by differences",
          "[decoupled]") {
  // The second model has a pole of 1/D at 1112 px: Newton from far outside creeps next to
  // it, and a step-size test alone once stopped there (405 px off).
  for (const std::vector<double>& lambda : {std::vector<double>{-0.25, 0.02}, std::vector<double>{-0.6779067, -0.1056245},
                                            std::vector<double>{-0.1, 0.01, -0.002}}) {
    DivisionModel m(int(lambda.size()));
    m.set_params(lambda);
    m.set_centre({639.1, 479.5});
    double worst = 0, worst_bracketed = 0;
    for (double rd = 0.5; rd < 0.999 * std::min(m.valid_radius(), 1500.0); rd += 7.3) {
      const cv::Point2d qd(639.1 + 0.6 * rd, 479.5 - 0.8 * rd);
      const auto qo = m.undistort(qd);
      REQUIRE(qo);
      const auto a = m.distort(*qo);
      const auto b = m.distort_with_jacobians_near(*qo, qd + cv::Point2d(0.7, -0.4), nullptr, nullptr, nullptr);
      REQUIRE(a);
      REQUIRE(b);
      worst_bracketed = std::max(worst_bracketed, cv::norm(*a - qd));
      worst = std::max(worst, cv::norm(*b - qd));
    }
    CHECK(worst_bracketed < 1e-9);
    CHECK(worst < 1e-9);
    // Jacobians of the near form against central differences of distort
    const cv::Point2d qd(639.1 + 300, 479.5 + 200), qo = *m.undistort(qd);
    Eigen::Matrix2d Jin, Jc;
    Matrix2Xd Jp;
    REQUIRE(m.distort_with_jacobians_near(qo, qd, &Jin, &Jp, &Jc));
    const double h = 1e-3;
    for (int k = 0; k < 2; ++k) {
      const cv::Point2d e(k == 0 ? h : 0, k == 1 ? h : 0);
      const cv::Point2d d = (*m.distort(qo + e) - *m.distort(qo - e)) / (2 * h);
      CHECK(std::abs(d.x - Jin(0, k)) <= 1e-6 * Jin.norm());
      CHECK(std::abs(d.y - Jin(1, k)) <= 1e-6 * Jin.norm());
      DivisionModel mp = m, mm = m;
      mp.set_centre(m.centre() + e);
      mm.set_centre(m.centre() - e);
      const cv::Point2d dc = (*mp.distort(qo) - *mm.distort(qo)) / (2 * h);
      CHECK(std::abs(dc.x - Jc(0, k)) <= 1e-6 * Jc.norm());
      CHECK(std::abs(dc.y - Jc(1, k)) <= 1e-6 * Jc.norm());
    }
    for (size_t k = 0; k < lambda.size(); ++k) {
      const double hp = 1e-6;
      std::vector<double> lp = lambda, lm = lambda;
      lp[k] += hp;
      lm[k] -= hp;
      DivisionModel mp = m, mm = m;
      mp.set_params(lp);
      mm.set_params(lm);
      const cv::Point2d dp = (*mp.distort(qo) - *mm.distort(qo)) / (2 * hp);
      CHECK(std::abs(dp.x - Jp(0, k)) <= 1e-6 * Jp.col(k).norm());
      CHECK(std::abs(dp.y - Jp(1, k)) <= 1e-6 * Jp.col(k).norm());
    }
  }
}

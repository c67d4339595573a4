// The zhang method on the simulator's data (core/sim/simulate.h, rectilinear lens = exact
// pin-hole, which every radial model contains at k = 0): over 10 seeds the recovered K is
// within 3 sigma of the truth, sigma from the LM covariance (Schur complement); the
// pipeline fills every field and the test-view RMS matches the noise.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.h"
#include "core/calibrate/calibrate.h"
#include "core/calibrate/heldout.h"
#include "core/camera/registry.h"
#include "core/solve/refine_lm.h"
#include "core/sim/simulate.h"
#include "core/pinhole/zhang.h"

using namespace decal;

namespace {
SimulationSpec spec_for(unsigned seed) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  SimulationSpec s = default_spec(Lens::Rectilinear, 750, 640, 480, board);
  s.principal_point = {318, 243};
  s.skew = 0.0;
  s.n_images = 15;
  s.n_test_images = 5;
  s.noise_px = 0.5;
  s.seed = seed;
  return s;
}
}  // namespace

TEST_CASE("zhang on simulated rectilinear views: K within 3 sigma over 10 seeds", "[zhang]") {
  int within = 0;
  double worst_z = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const SimulationSpec spec = spec_for(seed);
    const Simulation sim = simulate(spec);
    const Observations obs = observations_of(sim.train, spec.board);
    const ZhangInit init = zhang_closed_form(spec.board, obs);
    auto model = make_distortion_model("poly-r2-r4");
    model->set_params(linear_distortion_guess(spec.board, obs, init, *model, {0, 1}));
    cv::Matx33d K = init.K;
    auto poses = init.poses;
    const LmResult r = refine_lm(spec.board, obs, K, model.get(), poses);
    REQUIRE(r.free_intrinsics.size() == 7);  // fx fy cx cy skew k1 k2
    const double truth[5] = {750, 750, 318, 243, 0};
    const double got[5] = {K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1)};
    for (int i = 0; i < 5; ++i) {
      const double sigma = std::sqrt(r.intrinsics_covariance(i, i));
      const double z = std::abs(got[i] - truth[i]) / sigma;
      INFO("seed " << seed << " parameter " << i << " got " << got[i] << " sigma " << sigma);
      CHECK(sigma > 0.0);
      CHECK(sigma < 3.0);  // the set-up determines K to a few px at 0.5 px noise
      CHECK(z < 3.0);
      within += z < 3.0;
      worst_z = std::max(worst_z, z);
    }
  }
  INFO("worst |error| / sigma over 10 seeds x 5 parameters: " << worst_z);
  CHECK(within == 50);
}

TEST_CASE("calibrate --method zhang fills the calibration and test RMS matches the noise", "[zhang]") {
  const SimulationSpec spec = spec_for(3);
  const Simulation sim = simulate(spec);
  const Observations obs = observations_of(sim.train, spec.board);
  CalibrateOptions o;
  o.method = "zhang";
  o.model = "poly-r-r2";
  const Calibration cal = calibrate(spec.board, obs, cv::Size(640, 480), o);
  CHECK(cal.method == "zhang");
  REQUIRE(cal.camera.distortion);
  CHECK(cal.camera.distortion->name() == "poly-r-r2");
  CHECK(cal.poses.size() == 15);
  CHECK(cal.per_view_rms.size() == 15);
  CHECK(cal.image_names.size() == 15);
  CHECK(cal.image_names[0] == sim.train[0].name);
  CHECK(cal.used_points + [&] { int n = 0; for (int k : cal.per_view_outliers) n += k; return n; }() == 15 * 165);
  CHECK(cal.iterations > 0);
  CHECK(cal.seconds > 0);
  CHECK(cal.square_size == 19.8);
  CHECK(cal.length_unit == "mm");
  CHECK_FALSE(cal.calibration_time.empty());
  // 2-D RMS of N(0, 0.5^2) per coordinate is 0.5 sqrt(2) (less the fitted degrees of freedom).
  CHECK(cal.rms == Approx(0.5 * std::sqrt(2.0)).epsilon(0.05));
  double s2 = 0;
  for (double r : cal.per_view_rms) s2 += r * r * 165;
  CHECK(std::sqrt(s2 / (15 * 165)) == Approx(cal.rms).epsilon(0.01));
  // poly-r-r2 at k ~ 0 is nearly OpenCV's; what remains is the skew OpenCV ignores
  // (|skew| * |y_d|, |y_d| < 0.4 on this imager).
  CHECK(cal.opencv_fit_max_px < std::abs(cal.camera.K(0, 1)) * 0.4 + 0.01);
  const Observations test = observations_of(sim.test, spec.board);
  const double test_rms = heldout_reprojection(cal, spec.board, test).rms_all_px;
  CHECK(test_rms == Approx(0.5 * std::sqrt(2.0)).epsilon(0.1));
  // On the training views themselves the PnP + LM poses give back the training RMS.
  CHECK(heldout_reprojection(cal, spec.board, obs).rms_all_px == Approx(cal.rms).epsilon(0.01));
}

TEST_CASE("calibrate rejects unknown methods and models for zhang", "[zhang]") {
  const SimulationSpec spec = spec_for(1);
  const Simulation sim = simulate(spec);
  const Observations obs = observations_of(sim.train, spec.board);
  CalibrateOptions o;
  o.method = "zhang";
  o.model = "rational";
  CHECK_THROWS_AS(calibrate(spec.board, obs, cv::Size(640, 480), o), InputError);
  o.method = "tsai";
  CHECK_THROWS_AS(calibrate(spec.board, obs, cv::Size(640, 480), o), InputError);
}

#include <catch2/catch.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/fit_check.h"
#include "core/error.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

Simulation wide_simulation(double noise) {
  const Board b = make_uniform_board(11, 8, 20, "mm");
  SimulationSpec s = default_spec(Lens::Equidistant, 200, 640, 480, b);
  s.noise_px = noise;
  s.seed = 5;
  return simulate(s);
}

}  // namespace

TEST_CASE("the corners' noise is estimated without a camera model", "[fit_check]") {
  for (double sigma : {0.1, 0.5}) {
    const Simulation sim = wide_simulation(sigma);
    const Board b = make_uniform_board(11, 8, 20, "mm");
    const auto n = corner_noise(b, observations_of(sim.train, b));
    REQUIRE(n);
    INFO("sigma " << sigma << " estimated " << n->sigma_px);
    CHECK(n->sigma_px == Approx(sigma).epsilon(0.15));
    CHECK(n->patches > 100);
  }
}

TEST_CASE("a calibration that does not follow its corners is refused", "[fit_check]") {
  const Simulation sim = wide_simulation(0.1);
  const Board b = make_uniform_board(11, 8, 20, "mm");
  const Observations obs = observations_of(sim.train, b);
  // decal's default follows an equidistant lens: accepted
  const Calibration good = calibrate(b, obs, {640, 480}, CalibrateOptions{});
  CHECK(good.rms < 0.2);
  CHECK_NOTHROW(refuse_unfollowed(good, b, obs));
  // the same camera with the distortion taken away is off by pixels at RMS ~ 30 noise levels
  Calibration bad = good;
  bad.camera.distortion = nullptr;
  fill_reprojection_stats(bad, b, obs);
  CHECK(bad.rms > 2.0);
  try {
    refuse_unfollowed(bad, b, obs);
    FAIL("not refused");
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    CHECK(what.find("model none does not follow the corners") != std::string::npos);
    CHECK(what.find("worst views: train-") != std::string::npos);
  }
}

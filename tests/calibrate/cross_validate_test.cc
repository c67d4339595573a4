#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/cross_validate.h"
#include "core/error.h"
#include "core/io/calibration_yaml.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

struct Case {
  Board board = make_uniform_board(11, 8, 20.0, "mm");
  Observations obs;
};

Case simulated(Lens lens, double f) {
  Case c;
  SimulationSpec spec = default_spec(lens, f, 640, 480, c.board);
  spec.n_images = 20;
  spec.n_test_images = 0;
  spec.noise_px = 0.2;
  spec.seed = 4;
  c.obs = observations_of(simulate(spec).train, c.board);
  return c;
}

CalibrateOptions zhang(const std::string& model) {
  CalibrateOptions o;
  o.method = "zhang";
  o.model = model;
  return o;
}

// The halves' difference a model owes to noise alone: each half's median projection 1-sigma
// (worst direction; core/calibrate/uncertainty.h), the two independent errors added.
double noise_level(const CrossValidationRun& r) {
  const double a = (*r.even.projection_uncertainty_px)[1], b = (*r.odd.projection_uncertainty_px)[1];
  return std::hypot(a, b);
}

}  // namespace

TEST_CASE("cross-validation: halves of a good data set agree to the noise, a misfit model does not", "[cross_validate]") {
  const cv::Size size(640, 480);
  // Equidistant f = 450 (corners to ~40 deg): the division model follows it; Zhang's
  // one-coefficient poly-r2 cannot (RMS 0.68 px at 0.2 px noise), though it passes the fit check.
  const Case c = simulated(Lens::Equidistant, 450);
  const CalibrateOptions good_opt;  // decoupled, division
  const Calibration good_main = calibrate(c.board, c.obs, size, good_opt);
  const CrossValidationRun good = cross_validate(c.board, c.obs, size, good_opt, good_main);
  CHECK(good.even.poses.size() == 10);
  CHECK(good.odd.poses.size() == 10);
  CHECK(good.even.camera.distortion->name() == good_main.camera.distortion->name());
  CHECK(good.diff_cells > 500);
  INFO("good: halves diff " << good.figures.halves_diff_rms_px << " noise level " << noise_level(good));
  // Measured: 0.077 px against 0.34 (and 0.025 / 0.15 px at 0.05 / 0.4 px noise, 1e-4 without).
  CHECK(good.figures.halves_diff_rms_px < 1.0 * noise_level(good));
  CHECK(good.figures.halves_diff_rms_px > 0.1 * noise_level(good));
  CHECK(good.figures.halves_diff_max_px >= good.figures.halves_diff_rms_px);
  CHECK(good.figures.heldout_rms_px == Approx(0.2 * std::sqrt(2.0)).epsilon(0.2));
  CHECK(good.even_on_odd.corners == 10 * 88);

  const CalibrateOptions bad_opt = zhang("poly-r2");
  const Calibration bad_main = calibrate(c.board, c.obs, size, bad_opt);
  const CrossValidationRun bad = cross_validate(c.board, c.obs, size, bad_opt, bad_main);
  INFO("misfit: halves diff " << bad.figures.halves_diff_rms_px << " noise level " << noise_level(bad) << ", held-out "
                              << bad.figures.heldout_rms_px);
  CHECK(bad.figures.halves_diff_rms_px > 4.0 * noise_level(bad));
  CHECK(bad.figures.halves_diff_rms_px > 10.0 * good.figures.halves_diff_rms_px);
  CHECK(bad.figures.heldout_rms_px > 2.0 * good.figures.heldout_rms_px);
}

TEST_CASE("cross-validation needs three views per half", "[cross_validate]") {
  Case c = simulated(Lens::Stereographic, 500);
  c.obs.views.resize(5);
  const Calibration main = calibrate(c.board, c.obs, {640, 480}, zhang("poly-r2-r4"));
  CHECK_THROWS_AS(cross_validate(c.board, c.obs, {640, 480}, zhang("poly-r2-r4"), main), InputError);
}

// A half that cannot hold the model is reported in the figures, not thrown: the main
// calibration stands. The even half here is three copies of one view (one board orientation:
// Zhang's closed form has no solution).
TEST_CASE("cross-validation: a half that cannot be calibrated is reported, not fatal", "[cross_validate]") {
  Case c = simulated(Lens::Stereographic, 500);
  c.obs.views.resize(8);
  for (size_t v = 0; v < c.obs.views.size(); v += 2) c.obs.views[v] = c.obs.views[0];
  const Calibration main = calibrate(c.board, c.obs, {640, 480}, zhang("poly-r2-r4"));
  CrossValidationRun r;
  REQUIRE_NOTHROW(r = cross_validate(c.board, c.obs, {640, 480}, zhang("poly-r2-r4"), main));
  CHECK_THAT(r.figures.failure, Catch::StartsWith("the even views (4): "));
  CHECK(std::isnan(r.figures.halves_diff_rms_px));
  CHECK(std::isnan(r.figures.heldout_rms_px));
  // the YAML carries the reason and .nan figures, and reads them back
  Calibration written = main;
  written.cross_validation = r.figures;
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/decal_cv_failure_test.yaml";
  write_calibration_yaml(path, written);
  const Calibration back = read_calibration_yaml(path);
  std::remove(path.c_str());
  REQUIRE(back.cross_validation);
  CHECK(back.cross_validation->failure == r.figures.failure);
  CHECK(std::isnan(back.cross_validation->halves_diff_rms_px));
  // both halves fitting: no failure
  Case good = simulated(Lens::Stereographic, 500);
  good.obs.views.resize(12);
  const Calibration good_main = calibrate(good.board, good.obs, {640, 480}, zhang("poly-r2-r4"));
  const CrossValidationRun g = cross_validate(good.board, good.obs, {640, 480}, zhang("poly-r2-r4"), good_main);
  CHECK(g.figures.failure == "");
  CHECK(std::isfinite(g.figures.heldout_rms_px));
}

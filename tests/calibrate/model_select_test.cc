// --model auto (core/calibrate/model_select.h) on simulated cameras whose truth is known: a
// fisheye past 90 degrees chooses kannala-brandt, a narrow lens is not calibrated worse than by
// the previous default (decoupled/division), a bowed board turns the bow on and a flat one
// keeps it off; failing candidates are skipped, and when all fail the first one's error is thrown.
#include <atomic>
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/heldout.h"
#include "core/calibrate/model_select.h"
#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

CalibrateOptions auto_options(bool select_bow = true) {
  CalibrateOptions o;
  o.model = kAutoModel;
  o.select_board_warp = select_bow;
  return o;
}

// The test views without noise: the held-out RMS on them is the calibration's
// projection error to the true lens (poses by PnP, intrinsics fixed).
Observations noise_free(const std::vector<SimulatedView>& views, const Board& board) {
  Observations o = observations_of(views, board);
  for (size_t v = 0; v < views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      if (o.views[v].present(i)) o.views[v].points[i] = views[v].distorted[i];
  return o;
}

double max_incidence_deg(const Simulation& sim, const Board& board) {
  double worst = 0;
  for (const auto& v : sim.train) {
    cv::Matx33d R;
    cv::Rodrigues(v.cam_from_board.rvec, R);
    for (int i = 0; i < board.size(); ++i) {
      if (!v.present[i]) continue;
      const cv::Point3d& p = board.points[i];
      const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + v.cam_from_board.tvec;
      worst = std::max(worst, std::atan2(std::hypot(X[0], X[1]), X[2]) * 180 / M_PI);
    }
  }
  return worst;
}

Simulation stereographic(double f, cv::Vec2d warp, unsigned seed) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  SimulationSpec spec = default_spec(Lens::Stereographic, f, 640, 480, board);
  spec.principal_point = {318, 243};
  spec.distortion_centre = {295, 267};
  spec.noise_px = 0.1;
  spec.seed = seed;
  spec.n_images = 15;
  spec.n_test_images = 5;
  spec.board_warp = warp;
  return simulate(spec);
}

}  // namespace

TEST_CASE("model auto: a fisheye with corners past 90 degrees chooses kannala-brandt", "[model_select]") {
  const Board board = make_uniform_board(10, 7, 30, "mm");
  SimulationSpec spec = default_spec(Lens::KannalaBrandt, 380, 1280, 800, board);
  spec.kb = {-0.03, 0.002, 0, 0};
  spec.max_incidence_deg = 110;
  spec.partial_fraction = 0.5;
  spec.noise_px = 0.2;
  spec.n_images = 12;
  spec.n_test_images = 4;
  spec.seed = 3;
  const Simulation sim = simulate(spec);
  REQUIRE(max_incidence_deg(sim, board) > 90);
  const Calibration cal = calibrate(board, observations_of(sim.train, board), {1280, 800}, auto_options());
  REQUIRE(cal.model_selection);
  CHECK(cal.model_selection->chosen == "zhang/kannala-brandt");
  CHECK(cal.camera.distortion->name() == "kannala-brandt");
  CHECK(cal.method == "zhang");
  CHECK(cal.model_selection->chosen_score < 0.3);  // held-out, sigma 0.2 px
  CHECK(cal.model_selection->board_warp_rule == "held-out error");
  CHECK(heldout_reprojection(cal, board, noise_free(sim.test, board)).rms_all_px < 0.1);
}

TEST_CASE("model auto: a narrow lens is calibrated no worse than by decoupled/division", "[model_select]") {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  for (unsigned seed : {1u, 2u}) {
    const Simulation sim = stereographic(750, {0, 0}, seed);
    const Observations obs = observations_of(sim.train, board), truth = noise_free(sim.test, board);
    const Calibration chosen = calibrate(board, obs, {640, 480}, auto_options());
    const Calibration division = calibrate(board, obs, {640, 480}, CalibrateOptions{});
    REQUIRE(chosen.model_selection);
    const double e_auto = heldout_reprojection(chosen, board, truth).rms_all_px;
    const double e_default = heldout_reprojection(division, board, truth).rms_all_px;
    INFO("seed " << seed << ": chosen " << chosen.model_selection->chosen << " " << e_auto << " px, division "
                 << e_default << " px, runner-up " << chosen.model_selection->runner_up);
    CHECK(e_auto <= 1.1 * e_default + 0.002);
    CHECK(e_auto < 0.05);  // sigma 0.1 px: well below the noise
  }
}

TEST_CASE("model auto: a bowed board turns the bow on, a flat board keeps it off", "[model_select]") {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  const Simulation bowed = stereographic(300, {0.3, -0.5}, 2);
  const Calibration b = calibrate(board, observations_of(bowed.train, board), {640, 480}, auto_options());
  REQUIRE(b.model_selection);
  CHECK(b.model_selection->board_warp_estimated);
  CHECK(b.board_warp_refined);
  CHECK(b.board_warp.kx == Approx(0.3).margin(0.05));
  CHECK(b.board_warp.ky == Approx(-0.5).margin(0.05));
  REQUIRE(b.model_selection->bowed_score);
  CHECK(*b.model_selection->bowed_score < *b.model_selection->flat_score);

  const Simulation flat = stereographic(300, {0, 0}, 2);
  const Calibration f = calibrate(board, observations_of(flat.train, board), {640, 480}, auto_options());
  REQUIRE(f.model_selection);
  CHECK_FALSE(f.model_selection->board_warp_estimated);
  CHECK_FALSE(f.board_warp_refined);
  REQUIRE(f.model_selection->flat_score);

  // --flat-board: not judged, flat
  const Calibration forced = calibrate(board, observations_of(bowed.train, board), {640, 480}, auto_options(false));
  REQUIRE(forced.model_selection);
  CHECK_FALSE(forced.board_warp_refined);
  CHECK(forced.model_selection->board_warp_rule == "--flat-board");
  CHECK_FALSE(forced.model_selection->bowed_score);
}

TEST_CASE("model auto: failing candidates are skipped, all failing throws the first one's error", "[model_select]") {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  const Simulation sim = stereographic(300, {0, 0}, 1);
  const Observations obs = observations_of(sim.train, board);
  const auto candidates = auto_candidates();
  REQUIRE(candidates.size() >= 2);
  const std::string first = to_string(candidates[0].first) + "/" + candidates[0].second;
  const RequestSolve real = [&](const Observations& o, const CalibrateOptions& r) {
    // the first candidate "cannot hold" these corners
    if (r.method + "/" + r.model == first) throw NumericalError("first candidate fails");
    CalibrateOptions exact = r;
    exact.reject_outliers = false;
    return calibrate(board, o, {640, 480}, exact);
  };
  const ModelChoice c = select_model(board, obs, auto_options(false), real);
  CHECK(c.record.chosen != first);
  REQUIRE(c.record.skipped.size() == 1);
  CHECK(c.record.skipped[0] == first + ": first candidate fails");

  std::atomic<int> calls{0};
  const RequestSolve failing = [&](const Observations&, const CalibrateOptions& r) -> Calibration {
    ++calls;
    if (r.method + "/" + r.model == first) throw NumericalError("the first one's reason");
    throw std::runtime_error("another reason");
  };
  try {
    select_model(board, obs, auto_options(), failing);
    FAIL("no exception");
  } catch (const NumericalError& e) {
    CHECK(std::string(e.what()) == "the first one's reason");
  }
  // each stops at its first failing fold (the folds run side by side: a later one may have started)
  CHECK(calls >= static_cast<int>(candidates.size()));
  CHECK(calls <= 2 * static_cast<int>(candidates.size()));
}

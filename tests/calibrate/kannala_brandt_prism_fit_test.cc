// kannala-brandt-prism on a simulated decentred fisheye past 90 degrees (core/sim/true_lens.h,
// decentred-fisheye): --model kannala-brandt-prism recovers the lens to well below what the radial
// kannala-brandt can reach, --model auto takes it by the held-out rule, and the YAML keeps its
// parameters exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/heldout.h"
#include "core/calibrate/model_select.h"
#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

// The held-out RMS on noise-free test views: the calibration's projection error to the true
// lens (poses by PnP, intrinsics fixed).
double error_to_truth(const Calibration& cal, const Board& board, const std::vector<SimulatedView>& views) {
  Observations o = observations_of(views, board);
  for (size_t v = 0; v < views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      if (o.views[v].present(i)) o.views[v].points[i] = views[v].distorted[i];
  return heldout_reprojection(cal, board, o).rms_all_px;
}

// The decentred fisheye of bench/nonradial.sh (corners to 100 degrees), fewer views.
Simulation decentred_fisheye(const Board& board) {
  SimulationSpec spec = default_spec(Lens::DecentredFisheye, 380, 1280, 800, board);
  spec.kb = {-0.016881187787615867, 0.018541858779441998, -0.0086581702514963652, 0.00046160661009222629};
  spec.decentring = {6e-4, -4e-4};
  spec.thin_prism = {8e-4, -1e-4, -6e-4, 1e-4};
  spec.max_incidence_deg = 100;
  spec.partial_fraction = 0.5;
  spec.noise_px = 0.1;
  spec.n_images = 10;
  spec.n_test_images = 4;
  spec.seed = 2;
  return simulate(spec);
}

CalibrateOptions zhang(const std::string& model) {
  CalibrateOptions o;
  o.method = "zhang";
  o.model = model;
  return o;
}

}  // namespace

TEST_CASE("kannala-brandt-prism recovers a decentred fisheye past 90 degrees, auto takes it",
          "[kannala-brandt-prism][model_select]") {
  const Board board = make_uniform_board(10, 7, 30, "mm");
  const Simulation sim = decentred_fisheye(board);
  const Observations obs = observations_of(sim.train, board);
  CalibrateOptions a;
  a.model = kAutoModel;
  const Calibration prism = calibrate(board, obs, {1280, 800}, a);
  REQUIRE(prism.model_selection);
  CHECK(prism.model_selection->chosen == "zhang/kannala-brandt-prism");
  CHECK(prism.model_selection->runner_up == "zhang/kannala-brandt");
  CHECK(prism.model_selection->chosen_score < prism.model_selection->runner_up_score * 0.99);
  REQUIRE(prism.camera.distortion->name() == "kannala-brandt-prism");

  const Calibration kb = calibrate(board, obs, {1280, 800}, zhang("kannala-brandt"));
  const double e_prism = error_to_truth(prism, board, sim.test), e_kb = error_to_truth(kb, board, sim.test);
  INFO("to the truth: kannala-brandt-prism " << e_prism << " px, kannala-brandt " << e_kb << " px");
  CHECK(e_prism < 0.1);  // sigma 0.1 px
  CHECK(e_kb > 2 * e_prism);

  // the YAML keeps the fitted parameters bit for bit
  const std::string path = "/tmp/decal_kbp_test_" + std::to_string(::getpid()) + ".yaml";
  write_calibration_yaml(path, prism);
  const Calibration back = read_calibration_yaml(path);
  std::remove(path.c_str());
  REQUIRE(back.camera.distortion);
  CHECK(back.camera.distortion->name() == "kannala-brandt-prism");
  CHECK(back.camera.distortion->params() == prism.camera.distortion->params());
  CHECK(back.camera.K == prism.camera.K);
}

// The board's bow (core/board_warp.h, --board-warp): its projection Jacobian by central
// differences, and its recovery from simulated bowed boards with both methods.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/io/calibration_yaml.h"
#include "core/camera/model.h"
#include "core/error.h"
#include "core/calibrate/calibrate.h"
#include "core/camera/registry.h"
#include "core/solve/refine_lm.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

Simulation bowed(double kx, double ky, unsigned seed, double f = 300) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  SimulationSpec spec = default_spec(Lens::Stereographic, f, 640, 480, board);
  spec.noise_px = 0.1;
  spec.seed = seed;
  spec.n_images = 15;
  spec.n_test_images = 0;
  spec.board_warp = {kx, ky};
  return simulate(spec);
}

}  // namespace

TEST_CASE("board bow: d q / d (kx, ky) matches central differences", "[warp]") {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  BoardWarp w = BoardWarp::for_board(board);
  w.kx = 0.4;
  w.ky = -0.7;
  const cv::Matx33d K(610, 0, 322, 0, 605, 238, 0, 0, 1);
  Pose pose{cv::Vec3d(0.3, -0.4, 0.2), cv::Vec3d(-90, -120, 600)};
  for (const char* name : {"division", "poly-r2-r4"}) {
    auto model = make_distortion_model(name);
    if (std::string(name) == "division") {
      model->set_domain(DistortionModel::Domain::Pixel);
      model->set_params({-0.3, 0.02});
      model->set_centre({315, 245});
    } else {
      model->set_params({-0.2, 0.05});
    }
    for (int j : {0, 37, 82, 164}) {
      const cv::Point3d& P = board.points[j];
      Eigen::Matrix2d Jw;
      const auto q = project_with_jacobians(K, model.get(), pose, P, nullptr, nullptr, nullptr, &w, &Jw);
      REQUIRE(q);
      for (int k = 0; k < 2; ++k) {
        const double h = 1e-4;
        BoardWarp wp = w, wm = w;
        (k == 0 ? wp.kx : wp.ky) += h;
        (k == 0 ? wm.kx : wm.ky) -= h;
        const cv::Point2d d = (*project_with_jacobians(K, model.get(), pose, P, nullptr, nullptr, nullptr, &wp) -
                               *project_with_jacobians(K, model.get(), pose, P, nullptr, nullptr, nullptr, &wm)) /
                              (2 * h);
        const double scale = std::max(1e-3, Jw.col(k).norm());
        CHECK(std::abs(d.x - Jw(0, k)) <= 1e-6 * scale);
        CHECK(std::abs(d.y - Jw(1, k)) <= 1e-6 * scale);
      }
    }
    // corners of the board do not move; its centre moves by kx + ky
    CHECK(w.apply(board.points[0]).z == Approx(0).margin(1e-12));
    CHECK(w.apply(board.points[board.size() - 1]).z == Approx(0).margin(1e-12));
  }
}

TEST_CASE("board bow is recovered from a bowed board and improves K; a flat board stays flat", "[warp]") {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  CalibrateOptions with;
  with.board_warp = true;
  CalibrateOptions without = with;
  without.board_warp = false;
  double err_with = 0, err_without = 0;
  for (unsigned seed : {2u, 3u}) {
    const Simulation sim = bowed(0.3, -0.5, seed);
    const Observations obs = observations_of(sim.train, board);
    const Calibration a = calibrate(board, obs, {640, 480}, with);
    const Calibration b = calibrate(board, obs, {640, 480}, without);
    CHECK(a.board_warp.kx == Approx(0.3).margin(0.03));
    CHECK(a.board_warp.ky == Approx(-0.5).margin(0.03));
    err_with += std::abs(a.camera.K(0, 0) - 300) + std::abs(a.camera.K(0, 2) - 319.5);
    err_without += std::abs(b.camera.K(0, 0) - 300) + std::abs(b.camera.K(0, 2) - 319.5);
    CHECK(a.rms < b.rms);
    const std::string yaml = format_calibration_yaml(a);
    CHECK(yaml.find("board_warp:") != std::string::npos);
    CHECK(format_calibration_yaml(b).find("board_warp:") == std::string::npos);
  }
  // measured: |dfx| + |dcx| summed over the two seeds 0.34 px with the bow, 2.42 px without
  CHECK(err_with < 1.0);
  CHECK(err_without > 2 * err_with);
  // flat board: the estimate stays near zero
  const Simulation flat = bowed(0, 0, 4);
  const Calibration c = calibrate(board, observations_of(flat.train, board), {640, 480}, with);
  CHECK(std::abs(c.board_warp.kx) < 0.03);
  CHECK(std::abs(c.board_warp.ky) < 0.03);
  // Zhang's method refines it too (a narrower lens, which its radial models can follow)
  CalibrateOptions zhang = with;
  zhang.method = "zhang";
  zhang.model = "poly-r2-r4";
  const Simulation narrow = bowed(0.3, -0.5, 5, 750);
  const Calibration z = calibrate(board, observations_of(narrow.train, board), {640, 480}, zhang);
  CHECK(z.board_warp_refined);
  CHECK(z.board_warp.kx == Approx(0.3).margin(0.1));
  CHECK(z.board_warp.ky == Approx(-0.5).margin(0.1));
  // --no-refine cannot refine it
  CalibrateOptions bad = with;
  bad.refine = false;
  CHECK_THROWS_AS(calibrate(board, observations_of(flat.train, board), {640, 480}, bad), InputError);
}

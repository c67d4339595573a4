#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/heldout.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

// Angle off the optical axis of a simulated corner (deg).
double incidence_deg(const SimulatedView& v, const Board& board, int j) {
  cv::Matx33d R;
  cv::Rodrigues(v.cam_from_board.rvec, R);
  const cv::Vec3d X = R * cv::Vec3d(board.points[j].x, board.points[j].y, board.points[j].z) + v.cam_from_board.tvec;
  return std::atan2(std::hypot(X[0], X[1]), X[2]) * 180.0 / CV_PI;
}

}  // namespace

// Test corners with 0.2 px noise, 1 % of them moved by 4..10 px (a detector's misses): the
// held-out RMS over the inliers is the noise's (poses fitted: sqrt(2) sigma per corner, a
// little less for the pose's own degrees of freedom), every planted corner is counted out and
// no clean one, and the RMS over all shows them.
TEST_CASE("held-out reprojection excludes and counts planted outliers", "[heldout]") {
  const Board board = make_uniform_board(11, 8, 20.0, "mm");
  SimulationSpec spec = default_spec(Lens::Equidistant, 450, 640, 480, board);
  spec.n_images = 12;
  spec.n_test_images = 8;
  spec.noise_px = 0.2;
  spec.seed = 5;
  const Simulation sim = simulate(spec);
  const Calibration cal = calibrate(board, observations_of(sim.train, board), {640, 480}, CalibrateOptions{});
  Observations test = observations_of(sim.test, board);

  const HeldOut clean = heldout_reprojection(cal, board, test);
  CHECK(clean.corners == 8 * 88);
  CHECK(clean.outliers == 0);
  CHECK(clean.rms_px == clean.rms_all_px);
  CHECK(clean.rms_px == Approx(0.2 * std::sqrt(2.0)).epsilon(0.15));
  REQUIRE(clean.poses.size() == 8);
  for (size_t v = 0; v < 8; ++v)  // the test poses are found (translation within 1 % of the distance)
    CHECK(cv::norm(clean.poses[v].tvec - sim.test[v].cam_from_board.tvec) <
          0.01 * cv::norm(sim.test[v].cam_from_board.tvec));

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int planted = 0;
  for (auto& v : test.views)
    for (size_t j = 3 + planted; j < v.points.size(); j += 97) {  // one corner per view
      const double mag = 4 + 6 * u(rng), ang = 2 * CV_PI * u(rng);
      v.points[j] += cv::Point2d(mag * std::cos(ang), mag * std::sin(ang));
      ++planted;
    }
  REQUIRE(planted == 8);
  const HeldOut h = heldout_reprojection(cal, board, test);
  CHECK(h.corners == clean.corners);
  CHECK(h.outliers == planted);
  CHECK(h.rms_px == Approx(clean.rms_px).epsilon(0.03));
  CHECK(h.rms_all_px > 2.5 * h.rms_px);
}

// A Kannala-Brandt lens whose test boards reach past 90 degrees off the axis: the views are
// placed from their rays (a PnP on X/Z would lose those corners or fail), every corner counts.
TEST_CASE("held-out reprojection places views that reach past 90 degrees", "[heldout]") {
  const Board board = make_uniform_board(10, 7, 30.0, "mm");
  SimulationSpec spec = default_spec(Lens::KannalaBrandt, 450, 1280, 800, board);
  spec.kb = {-0.00146, -0.00330, 0.00606, -0.00374};
  spec.n_images = 16;
  spec.n_test_images = 6;
  spec.noise_px = 0.1;
  spec.partial_fraction = 0.5;
  spec.seed = 2;
  const Simulation sim = simulate(spec);
  double widest = 0;
  for (const auto& v : sim.test)
    for (int j = 0; j < board.size(); ++j)
      if (v.present[j]) widest = std::max(widest, incidence_deg(v, board, j));
  REQUIRE(widest > 90.5);
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "kannala-brandt";
  const Calibration cal = calibrate(board, observations_of(sim.train, board), {1280, 800}, opt);
  const Observations test = observations_of(sim.test, board);
  const HeldOut h = heldout_reprojection(cal, board, test);
  int present = 0;
  for (const auto& v : test.views) present += v.count_present();
  CHECK(h.corners == present);
  CHECK(h.outliers == 0);
  CHECK(h.rms_px < 0.2);
}

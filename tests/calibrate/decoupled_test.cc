// Tests of the decoupled method: the rational and division models, the distortion fit, the
// projective correction and the decoupled calibration on simulated data.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/correction/projective.h"
#include "core/calibrate/calibrate.h"
#include "core/calibrate/decoupled.h"
#include "core/calibrate/method_policy.h"
#include "core/camera/division.h"
#include "core/camera/rational.h"
#include "core/solve/distortion_fit.h"
#include "core/error.h"
#include "core/sim/ideal_errors.h"
#include "core/sim/simulate.h"
#include "support/differences.h"

using namespace decal;
using decal::testing::central_difference;

namespace {

Board paper_board() { return make_uniform_board(11, 15, 19.8, "mm"); }

Simulation paper_simulation(Lens lens, double f, double noise, unsigned seed) {
  SimulationSpec s = default_spec(lens, f, 640, 480, paper_board());
  s.principal_point = {318, 243};
  s.distortion_centre = {295, 267};  // 23 px from the principal point
  s.noise_px = noise;
  s.seed = seed;
  return simulate(s);
}

}  // namespace






TEST_CASE("projective correction recovers the ideal points of a noise-free stereographic lens", "[decoupled]") {
  // f = 750, centre 23 px from the principal point. The correction's gauge (centre fixed,
  // unit scale there) is the simulator's own convention (lens_camera.h: the lens is a
  // radial map about c with unit scale at c), so no similarity is left to remove: the
  // corrected points are compared with the ideal ones directly.
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.0, 3);
  const Board b = paper_board();
  const Observations obs = observations_of(sim.train, b);
  ProjectiveOptions po;
  po.terms = 1;
  const ProjectiveCorrection pc = correct_projective(b, obs, {640, 480}, po);
  CHECK(ideal_errors(pc.corrected, sim).raw < 0.05);
  CHECK(pc.model->centre().x == Approx(295).margin(0.01));
  CHECK(pc.model->centre().y == Approx(267).margin(0.01));
  CHECK(pc.model->params()[0] == Approx(-1e6 / (4 * 750.0 * 750.0)).epsilon(1e-5));
  CHECK(pc.stats.kind == "projective");
  CHECK(pc.stats.objective_after < 1e-12 * pc.stats.objective_before + 1e-12);
}

TEST_CASE("projective correction at sigma 0.1 stays within 1.5 sigma of the ideal points", "[decoupled]") {
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.1, 2);
  const Board b = paper_board();
  const Observations obs = observations_of(sim.train, b);
  const ProjectiveCorrection pc = correct_projective(b, obs, {640, 480}, {});
  CHECK(ideal_errors(pc.corrected, sim).raw < 0.15);
  CHECK(pc.rms_px == Approx(0.1 * std::sqrt(2.0)).epsilon(0.1));  // 2-D noise RMS
}

TEST_CASE("decoupled calibration recovers K and poses on simulated stereographic data", "[decoupled]") {
  const Board b = paper_board();
  SECTION("noise-free: exact up to the solver tolerance") {
    const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.0, 1);
    CalibrateOptions o;
    DecoupledExtras ex;
    const Calibration cal = calibrate_decoupled(b, observations_of(sim.train, b), {640, 480}, o, &ex);
    CHECK(cal.camera.K(0, 0) == Approx(750).margin(1e-3));
    CHECK(cal.camera.K(1, 1) == Approx(750).margin(1e-3));
    CHECK(cal.camera.K(0, 2) == Approx(318).margin(1e-3));
    CHECK(cal.camera.K(1, 2) == Approx(243).margin(1e-3));
    CHECK(cal.rms < 1e-4);
    CHECK(cal.camera.distortion->name() == "division");
    CHECK(cal.camera.distortion->centre().x == Approx(295).margin(1e-3));
    for (size_t v = 0; v < cal.poses.size(); ++v)
      CHECK(cv::norm(cal.poses[v].tvec - sim.train[v].cam_from_board.tvec) < 1e-3);
  }
  SECTION("sigma 0.1, with the joint refinement: |df|, |dc| < 1 px, poses < 1.5 mm") {
    const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.1, 4);
    CalibrateOptions o;
    o.refine = true;
    const Calibration cal = calibrate_decoupled(b, observations_of(sim.train, b), {640, 480}, o);
    CHECK(std::abs(cal.camera.K(0, 0) - 750) < 1.0);
    CHECK(std::abs(cal.camera.K(1, 1) - 750) < 1.0);
    CHECK(std::abs(cal.camera.K(0, 2) - 318) < 1.0);
    CHECK(std::abs(cal.camera.K(1, 2) - 243) < 1.0);
    double pe = 0;
    for (size_t v = 0; v < cal.poses.size(); ++v) pe += cv::norm(cal.poses[v].tvec - sim.train[v].cam_from_board.tvec);
    CHECK(pe / cal.poses.size() < 1.5);
    CHECK(cal.rms == Approx(0.1 * std::sqrt(2.0)).epsilon(0.1));
    REQUIRE(cal.per_view_rms.size() == 15);
  }
}

TEST_CASE("decoupled calibration with the rational model", "[decoupled]") {
  const Board b = paper_board();
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.0, 5);
  CalibrateOptions o;
  o.model = "rational";
  DecoupledExtras ex;
  const Calibration cal = calibrate_decoupled(b, observations_of(sim.train, b), {640, 480}, o, &ex);
  // The rational family contains the 1-parameter division model, so noise-free
  // stereographic data are fitted exactly and K comes from the (exact) corrected points.
  CHECK(ex.fit_rms_px < 1e-6);
  CHECK(cal.camera.K(0, 0) == Approx(750).margin(1e-3));
  CHECK(cal.camera.K(0, 2) == Approx(318).margin(1e-3));
  CHECK(cal.rms < 1e-5);
}

TEST_CASE("decoupled calibration rejects bad options", "[decoupled]") {
  const Board b = paper_board();
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.0, 1);
  const Observations obs = observations_of(sim.train, b);
  CalibrateOptions o;
  CHECK_NOTHROW(validate_options(o));
  o.correction = "nonsense";
  CHECK_THROWS_AS(validate_options(o), InputError);
  CHECK_THROWS_AS(calibrate(b, obs, {640, 480}, o), InputError);
  o.correction = "projective";
  o.model = "opencv8";  // a normalized-domain model: Zhang's method only
  CHECK_THROWS_AS(validate_options(o), InputError);
  o.model = "nonsense";
  CHECK_THROWS_AS(validate_options(o), InputError);
  o.model = "rational";
  CHECK_NOTHROW(validate_options(o));
  o.focal_weight = 1;
  o.correction = "paper";
  CHECK_THROWS_AS(validate_options(o), InputError);
  Observations two = obs;
  two.views.resize(2);
  CHECK_THROWS_AS(calibrate_decoupled(b, two, {640, 480}, CalibrateOptions{}), NumericalError);
}

#include <cstdio>
#include <fstream>

#include <opencv2/calib3d.hpp>

#include "core/io/calibration_yaml.h"
#include "core/calibrate/opencv_fit.h"

TEST_CASE("decoupled YAML works with OpenCV and its opencv_fit figures are what OpenCV sees", "[decoupled]") {
  const Board b = paper_board();
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.1, 2);
  const Observations obs = observations_of(sim.train, b);
  CalibrateOptions o;
  o.reject_outliers = false;
  const Calibration cal = calibrate(b, obs, {640, 480}, o);
  const std::string path = std::string(DECAL_BINARY) + ".decoupled_yaml_test.yaml";
  write_calibration_yaml(path, cal);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  REQUIRE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  const double rms_reported = double(fs["opencv_fit_rms_px"]), max_reported = double(fs["opencv_fit_max_px"]);
  fs.release();
  std::remove(path.c_str());
  REQUIRE(K.rows == 3);
  REQUIRE(D.total() == 8);
  // The observed region: the samples the fit itself uses (core/calibrate/opencv_fit.h).
  const auto samples = opencv_fit_samples(cal, obs);
  REQUIRE(samples.size() > 100);
  std::vector<cv::Point3d> rays;
  std::vector<cv::Point2d> pixels;
  for (const auto& s : samples) {
    rays.emplace_back(s.ray.x, s.ray.y, 1.0);
    pixels.push_back(s.pixel);
  }
  // projectPoints with the YAML's K and coefficients vs decal's own model
  std::vector<cv::Point2d> projected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, projected);
  double s2 = 0, mx = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const double e = cv::norm(projected[i] - pixels[i]);
    s2 += e * e;
    mx = std::max(mx, e);
  }
  const double rms = std::sqrt(s2 / pixels.size());
  CHECK(rms == Approx(rms_reported).epsilon(1e-6).margin(1e-9));
  CHECK(mx == Approx(max_reported).epsilon(1e-6).margin(1e-9));
  CHECK(rms_reported < 0.5);  // f = 750: measured 0.12 px (OpenCV's 8 coefficients, observed region)
  // undistortPoints (iterated to convergence) then decal's projection: the same difference
  // seen from the other side, equal to first order
  std::vector<cv::Point2d> undist;
  cv::undistortPoints(pixels, undist, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  double u2 = 0, round_trip = 0;
  std::vector<cv::Point3d> back_rays;
  for (const auto& u : undist) back_rays.emplace_back(u.x, u.y, 1.0);
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(back_rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, reprojected);
  for (size_t i = 0; i < pixels.size(); ++i) {
    round_trip = std::max(round_trip, cv::norm(reprojected[i] - pixels[i]));
    auto q = cal.project({undist[i].x, undist[i].y, 1.0});
    REQUIRE(q);
    u2 += (*q - pixels[i]).dot(*q - pixels[i]);
  }
  CHECK(round_trip < 1e-6);  // the TermCriteria made OpenCV's undistortion exact
  CHECK(std::sqrt(u2 / pixels.size()) == Approx(rms_reported).epsilon(0.25));
}

TEST_CASE("projective correction with the rational and poly families", "[decoupled]") {
  // Noise-free stereographic f = 750: the rational family contains the 1-coefficient
  // division map, so in its first-order gauge at the division centre it is exact; poly-r2
  // (distort direction r_d = r (1 + k1 r^2)) is not, and must still be close at f = 750.
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.0, 3);
  const Board b = paper_board();
  Observations obs = observations_of(sim.train, b);
  obs.views.resize(6);  // the rational path iterates distort(): keep the test short
  Simulation kept = sim;  // the 6 views corrected
  kept.train.resize(obs.views.size());
  auto rms_vs_ideal = [&](const ProjectiveCorrection& pc) { return ideal_errors(pc.corrected, kept).raw; };
  ProjectiveOptions o;
  o.family = "rational";
  o.family_gauge = method_policy(o.family).correction_gauge;
  o.family_fit_centre = method_policy(o.family).fit_centre;
  const ProjectiveCorrection rat = correct_projective(b, obs, {640, 480}, o);
  CHECK(rat.model->name() == "rational");
  CHECK(rat.rms_px < 1e-6);
  CHECK(rms_vs_ideal(rat) < 0.05);
  o.family = "poly-r2";
  o.family_gauge = method_policy(o.family).correction_gauge;
  o.family_fit_centre = method_policy(o.family).fit_centre;
  const ProjectiveCorrection poly = correct_projective(b, obs, {640, 480}, o);
  CHECK(poly.model->name() == "poly-r2");
  CHECK(poly.rms_px > 1e-4);   // not exact for this lens ...
  CHECK(poly.rms_px < 0.5);    // ... but close at f = 750
  o.family = "nonsense";
  CHECK_THROWS_AS(correct_projective(b, obs, {640, 480}, o), InputError);
}

TEST_CASE("decoupled calibration without the joint refinement", "[decoupled]") {
  // Steps 1-3 only: K from Zhang on the corrected points. Equisolid f = 320 (no family is
  // exact; BIC keeps 3 division coefficients), sigma = 0.1: measured |df| 0.2, |dc| 0.25 px.
  const Board b = paper_board();
  const Simulation sim = paper_simulation(Lens::Equisolid, 320, 0.1, 1);
  CalibrateOptions o;
  o.refine = false;
  DecoupledExtras ex;
  const Calibration cal = calibrate_decoupled(b, observations_of(sim.train, b), {640, 480}, o, &ex);
  CHECK(std::abs(cal.camera.K(0, 0) - 320) < 1.0);
  CHECK(std::abs(cal.camera.K(1, 1) - 320) < 1.0);
  CHECK(std::abs(cal.camera.K(0, 2) - 318) < 1.0);
  CHECK(std::abs(cal.camera.K(1, 2) - 243) < 1.0);
  CHECK(cal.camera.distortion->params().size() == 3);
  CHECK(ex.fit_rms_px < 0.2);
  CHECK(ex.pinhole_rms_px < 1.0);
}

TEST_CASE("projective correction leaves out corners near 90 deg of an equidistant lens", "[decoupled]") {
  // Equidistant f = 200 at 640x480: the simulator places corners up to ~90 deg incidence,
  // where the pin-hole image is at infinity. Those corners are excluded (stretch > 50x);
  // the rest are corrected to 0.24 px RMS up to 65 deg (measured, seed 1: 2.4 sigma, short
  // of the correction's 2 sigma target; the 3-coefficient division map is not exact for this lens).
  const Simulation sim = paper_simulation(Lens::Equidistant, 200, 0.1, 1);
  const Board b = paper_board();
  const Observations obs = observations_of(sim.train, b);
  const ProjectiveCorrection pc = correct_projective(b, obs, {640, 480}, {});
  CHECK(pc.excluded_points > 0);
  CHECK(pc.rms_px == Approx(0.1 * std::sqrt(2.0)).epsilon(0.1));
  const cv::Matx33d K = sim.spec.K();
  double e2 = 0;
  int n = 0;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int i = 0; i < b.size(); ++i) {
      const cv::Point2d x = apply_K_inverse(K, sim.train[v].ideal[i]);
      if (std::atan(std::hypot(x.x, x.y)) > 65.0 * M_PI / 180 || !(pc.corrected.views[v].weights[i] > 0)) continue;
      const auto d = pc.corrected.views[v].points[i] - sim.train[v].ideal[i];
      e2 += d.dot(d);
      ++n;
    }
  REQUIRE(n > 1000);
  CHECK(std::sqrt(e2 / n) < 0.3);
}


TEST_CASE("one decoupled start serves a flat and a bowed finish with the numbers of fresh solves", "[decoupled]") {
  const Board b = paper_board();
  const Simulation sim = paper_simulation(Lens::Stereographic, 750, 0.1, 3);
  Observations obs = observations_of(sim.train, b);
  obs.views.resize(6);  // quick
  CalibrateOptions flat;
  flat.loose = true;
  CalibrateOptions bowed = flat;
  bowed.board_warp = true;
  const DecoupledStart start = decoupled_start(b, obs, {640, 480}, flat);
  CHECK(start.serves(bowed));
  CalibrateOptions other = flat;
  other.model = "rational";
  CHECK_FALSE(start.serves(other));
  CHECK_THROWS(decoupled_finish(start, b, obs, {640, 480}, other));
  for (const CalibrateOptions& o : {bowed, flat}) {  // the start is not changed by a finish
    const Calibration reused = decoupled_finish(start, b, obs, {640, 480}, o);
    const Calibration fresh = calibrate_decoupled(b, obs, {640, 480}, o);
    for (int i = 0; i < 9; ++i) CHECK(reused.camera.K.val[i] == fresh.camera.K.val[i]);
    CHECK(reused.camera.distortion->params() == fresh.camera.distortion->params());
    CHECK(reused.rms == fresh.rms);
    CHECK(reused.board_warp_refined == o.board_warp);
  }
}

// Tests of the projective correction's J_FL focal-length regulariser
// (core/correction/projective.h, ProjectiveOptions::focal_weight): the f_v^2 formula on an
// exact pin-hole view, the analytic Jacobians of its residual rows against central
// differences, and the correction with w > 0 on simulated data (no bias when the principal
// point is the distortion centre, fitted f, degenerate views, bad options).
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/correction/projective.h"
#include "core/error.h"
#include "core/sim/ideal_errors.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

Board jfl_board() { return make_uniform_board(11, 15, 19.8, "mm"); }

// The normalised homography unknowns of core/correction/projective.cc from a pixel
// image_from_board H: H~ = Ti H Tb^-1, q~ = (q - o) / si, p~ = (p - pbar) / sb, h33 = 1.
Eigen::Matrix<double, 8, 1> normalised(const cv::Matx33d& H, cv::Point2d o, double si, cv::Point2d pbar, double sb) {
  const cv::Matx33d Ti(1 / si, 0, -o.x / si, 0, 1 / si, -o.y / si, 0, 0, 1);
  const cv::Matx33d Tb_inv(sb, 0, pbar.x, 0, sb, pbar.y, 0, 0, 1);
  cv::Matx33d Hn = Ti * H * Tb_inv;
  Hn *= 1.0 / Hn(2, 2);
  Eigen::Matrix<double, 8, 1> h;
  for (int i = 0; i < 8; ++i) h[i] = Hn.val[i];
  return h;
}

cv::Matx33d homography_of(const std::vector<cv::Point2d>& image, const Board& b) {
  std::vector<cv::Point2d> board;
  for (const auto& p : b.points) board.emplace_back(p.x, p.y);
  return cv::Matx33d(cv::findHomography(board, image, 0));
}

// RMS |corrected - ideal| over all corners present, after the least-squares similarity
// the gauge may leave (core/sim/ideal_errors.h).
double sim_error(const Observations& corrected, const Simulation& sim) { return ideal_errors(corrected, sim).sim; }

Simulation stereographic_250(double sigma, unsigned seed, int views = 15) {
  SimulationSpec s = default_spec(Lens::Stereographic, 250, 640, 480, jfl_board());  // pp = centre
  s.noise_px = sigma;
  s.seed = seed;
  s.n_images = views;
  s.n_test_images = 0;
  return simulate(s);
}

}  // namespace

TEST_CASE("J_FL f_v^2 of an exact pin-hole view is f^2 for both orthogonal pairs", "[decoupled][jfl]") {
  // Rectilinear lens = pin-hole: ideal = distorted. Principal point off the image centre.
  SimulationSpec s = default_spec(Lens::Rectilinear, 250, 640, 480, jfl_board());
  s.principal_point = {318, 243};
  s.distortion_centre = {318, 243};
  s.n_images = 4;
  s.n_test_images = 0;
  const Simulation sim = simulate(s);
  const Board b = jfl_board();
  const Eigen::Vector2d c(318, 243);
  const cv::Matx33d K = s.K();
  for (const auto& view : sim.train) {
    // The exact pin-hole homography K [r1 r2 t] of the simulated pose (board units).
    cv::Matx33d R;
    cv::Rodrigues(view.cam_from_board.rvec, R);
    const cv::Vec3d t = view.cam_from_board.tvec;
    const cv::Matx33d H = K * cv::Matx33d(R(0, 0), R(0, 1), t[0], R(1, 0), R(1, 1), t[1], R(2, 0), R(2, 1), t[2]);
    for (int i = 0; i < b.size(); i += 17) {  // it is the simulator's ideal image
      const cv::Vec3d q = H * cv::Vec3d(b.points[i].x, b.points[i].y, 1);
      REQUIRE(std::hypot(q[0] / q[2] - view.ideal[i].x, q[1] / q[2] - view.ideal[i].y) < 1e-9);
    }
    const Eigen::Vector3d v1(H(0, 0), H(1, 0), H(2, 0)), v2(H(0, 1), H(1, 1), H(2, 1));
    CHECK(focal_squared_from_vanishing_points(v1, v2, c) == Approx(250.0 * 250.0).epsilon(1e-9));
    CHECK(focal_squared_from_vanishing_points(v1 + v2, v1 - v2, c) == Approx(250.0 * 250.0).epsilon(1e-9));
    // The residual rows in the correction's normalised coordinates vanish at phi = f^2.
    FocalScale fs;
    fs.image_centre = {319.5, 239.5};
    fs.image_scale = 320;
    fs.f_ref = 240;
    fs.sqrt_w = 1;
    const auto h = normalised(H, {319.5, 239.5}, 320, {99, 138.6}, 61.3);
    const bool use[2] = {true, true};
    double r[2];
    REQUIRE(focal_pair_residuals(h, c, 250.0 * 250.0 / (240.0 * 240.0), fs, use, r, nullptr, nullptr, nullptr) == 2);
    CHECK(std::abs(r[0]) < 1e-9 * 250);
    CHECK(std::abs(r[1]) < 1e-9 * 250);
    // and 1 px of focal disagreement is ~1 px of residual (w = 1)
    REQUIRE(focal_pair_residuals(h, c, 251.0 * 251.0 / (240.0 * 240.0), fs, use, r, nullptr, nullptr, nullptr) == 2);
    CHECK(r[0] == Approx(-(251.0 * 251.0 - 250.0 * 250.0) / (2 * 240.0)).epsilon(1e-8));
  }
}

TEST_CASE("J_FL residual Jacobians in h phi and centre match central differences", "[decoupled][jfl]") {
  const Simulation sim = stereographic_250(0.0, 4, 5);
  const Board b = jfl_board();
  FocalScale fs;
  fs.image_centre = {319.5, 239.5};
  fs.image_scale = 320;
  fs.f_ref = 247;
  fs.sqrt_w = std::sqrt(3.0);
  const Eigen::Vector2d c(305.2, 251.7);
  const double phi = 1.07;
  for (int mask = 1; mask <= 3; ++mask) {
    const bool use[2] = {(mask & 1) != 0, (mask & 2) != 0};
    const int rows_expected = int(use[0]) + int(use[1]);
    for (const auto& view : sim.train) {
      const auto h = normalised(homography_of(view.ideal, b), {319.5, 239.5}, 320, {99, 138.6}, 61.3);
      double r[2];
      Eigen::Matrix<double, 2, 8> Jh;
      Eigen::Vector2d Jp;
      Eigen::Matrix2d Jc;
      REQUIRE(focal_pair_residuals(h, c, phi, fs, use, r, &Jh, &Jp, &Jc) == rows_expected);
      auto eval = [&](const Eigen::Matrix<double, 8, 1>& hh, const Eigen::Vector2d& cc, double pp) {
        double rr[2] = {0, 0};
        focal_pair_residuals(hh, cc, pp, fs, use, rr, nullptr, nullptr, nullptr);
        return Eigen::Vector2d(rr[0], rr[1]);
      };
      auto check = [&](double analytic, double numeric, double row_scale) {
        CHECK(std::abs(analytic - numeric) <= 1e-6 * std::max(std::abs(analytic), 1e-3 * row_scale));
      };
      for (int k = 0; k < rows_expected; ++k) {
        const double row_scale = Jh.row(k).cwiseAbs().maxCoeff();
        for (int j = 0; j < 8; ++j) {
          const double step = 1e-6 * std::max(1.0, std::abs(h[j]));
          Eigen::Matrix<double, 8, 1> hp = h, hm = h;
          hp[j] += step;
          hm[j] -= step;
          check(Jh(k, j), (eval(hp, c, phi)[k] - eval(hm, c, phi)[k]) / (2 * step), row_scale);
        }
        for (int j = 0; j < 2; ++j) {
          Eigen::Vector2d cp = c, cm = c;
          cp[j] += 1e-3;
          cm[j] -= 1e-3;
          check(Jc(k, j), (eval(h, cp, phi)[k] - eval(h, cm, phi)[k]) / 2e-3, std::abs(Jc(k, j)));
        }
        check(Jp[k], (eval(h, c, phi + 1e-6)[k] - eval(h, c, phi - 1e-6)[k]) / 2e-6, std::abs(Jp[k]));
      }
    }
  }
}

TEST_CASE("J_FL on a stereographic lens with the principal point at the centre is unbiased and fits f", "[decoupled][jfl]") {
  // pp = distortion centre (J_FL's assumption), stereographic f = 250, sigma = 0.1, 15 views,
  // seeds 1..5: the mean similarity-removed error to the truth does not grow with w = 1
  // (measured 0.100 -> 0.077 px; per seed it may: 0.075 -> 0.100 px at seed 2, hence the mean)
  // and every seed stays within 1.5 sigma; sqrt(phi) within 1 % of f.
  const Board b = jfl_board();
  double sum_off = 0, sum_on = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Simulation sim = stereographic_250(0.1, seed);
    const Observations obs = observations_of(sim.train, b);
    const ProjectiveCorrection off = correct_projective(b, obs, {640, 480}, {});
    ProjectiveOptions po;
    po.focal_weight = 1;
    const ProjectiveCorrection on = correct_projective(b, obs, {640, 480}, po);
    const double e_off = sim_error(off.corrected, sim), e_on = sim_error(on.corrected, sim);
    INFO("seed " << seed << ": sim error w = 0: " << e_off << " px, w = 1: " << e_on << " px; f = "
                 << on.focal_px.value_or(0) << ", pairs " << on.focal_pairs);
    sum_off += e_off;
    sum_on += e_on;
    CHECK(e_on < 0.15);
    REQUIRE(on.focal_px);
    CHECK(*on.focal_px == Approx(250).epsilon(0.01));
    CHECK(on.focal_degenerate_views.empty());
    CHECK(on.focal_pairs >= 15);  // pairs with a vanishing point near infinity are left out
    CHECK(on.focal_cost > 0);
    CHECK(on.rms_px == Approx(0.1 * std::sqrt(2.0)).epsilon(0.1));
    // w = 0: no J_FL unknown, no J_FL rows
    CHECK_FALSE(off.focal_px);
    CHECK(off.focal_pairs == 0);
    CHECK(off.residual_count == 2 * 15 * b.size());
    CHECK(on.residual_count == 2 * 15 * b.size() + on.focal_pairs);
  }
  INFO("mean sim error w = 0: " << sum_off / 5 << " px, w = 1: " << sum_on / 5 << " px");
  CHECK(sum_on <= sum_off);
}

TEST_CASE("J_FL leaves out a fronto-parallel view and fails when every view is one", "[decoupled][jfl]") {
  const Board b = jfl_board();
  Simulation sim = stereographic_250(0.1, 3);
  SimulationSpec flat = sim.spec;
  flat.min_tilt_deg = 0;
  flat.max_tilt_deg = 0.2;
  flat.n_images = 4;
  flat.seed = 9;
  const Simulation flats = simulate(flat);
  sim.train.push_back(flats.train[0]);
  sim.train.back().name = "flat.png";
  const Observations obs = observations_of(sim.train, b);
  ProjectiveOptions po;
  po.focal_weight = 1;
  const ProjectiveCorrection r = correct_projective(b, obs, {640, 480}, po);
  REQUIRE(r.focal_degenerate_views.size() == 1);
  CHECK(r.focal_degenerate_views[0] == 15);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("flat.png") != std::string::npos);
  REQUIRE(r.focal_px);
  CHECK(*r.focal_px == Approx(250).epsilon(0.01));
  CHECK(sim_error(r.corrected, sim) < 0.15);

  const Observations all_flat = observations_of(flats.train, b);
  CHECK_THROWS_AS(correct_projective(b, all_flat, {640, 480}, po), NumericalError);
}

TEST_CASE("J_FL refuses a negative or non-finite weight and other families", "[decoupled][jfl]") {
  const Board b = jfl_board();
  const Simulation sim = stereographic_250(0.1, 1, 4);
  const Observations obs = observations_of(sim.train, b);
  ProjectiveOptions po;
  po.focal_weight = -1;
  CHECK_THROWS_AS(correct_projective(b, obs, {640, 480}, po), InputError);
  po.focal_weight = std::nan("");
  CHECK_THROWS_AS(correct_projective(b, obs, {640, 480}, po), InputError);
  po.focal_weight = 1;
  po.family = "rational";
  CHECK_THROWS_AS(correct_projective(b, obs, {640, 480}, po), InputError);
}

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/outliers.h"

using namespace decal;

namespace {

// Residuals of `views` x `per_view` corners: N(0, sigma^2) per axis, plus gross errors of
// 5..30 px at the indices in `gross` (view * per_view + i).
struct Synthetic {
  Observations obs;
  Residuals res;
  std::set<int> gross;
};

Synthetic synthetic_residuals(int views, int per_view, double sigma, double gross_fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Synthetic s;
  s.obs.width = per_view;
  s.obs.height = 1;
  for (int v = 0; v < views; ++v) {
    View view;
    view.name = "v" + std::to_string(v);
    view.points.assign(per_view, cv::Point2d(0, 0));
    view.weights.assign(per_view, 1.0);
    std::vector<std::optional<cv::Point2d>> r(per_view);
    for (int i = 0; i < per_view; ++i) {
      r[i] = cv::Point2d(n(rng), n(rng));
      if (u(rng) < gross_fraction) {
        const double mag = 5 + 25 * u(rng), ang = 2 * CV_PI * u(rng);
        *r[i] += cv::Point2d(mag * std::cos(ang), mag * std::sin(ang));
        s.gross.insert(v * per_view + i);
      }
    }
    s.obs.views.push_back(view);
    s.res.push_back(r);
  }
  return s;
}

}  // namespace

TEST_CASE("robust sigma ignores gross outliers and the threshold finds them", "[outliers]") {
  const double sigma = 0.3;
  Synthetic s = synthetic_residuals(20, 100, sigma, 0.02, 7);
  REQUIRE(s.gross.size() > 20);
  const auto t = robust_threshold(s.res, s.obs);
  REQUIRE(t.has_value());
  // MAD of 4000 Gaussian components: standard error ~ 1.67 sigma / sqrt(4000) = 2.6 %;
  // 2 % contamination biases it up by ~ 2.5 %.
  CHECK(t->sigma_px == Approx(sigma).epsilon(0.08));
  CHECK(t->threshold_px == Approx(5 * t->sigma_px));
  const std::vector<int> rejected = mark_outliers(s.obs, s.res, t->threshold_px);
  int false_positive = 0, missed = 0;
  for (int v = 0; v < 20; ++v)
    for (int i = 0; i < 100; ++i) {
      const bool is_gross = s.gross.count(v * 100 + i) > 0;
      const bool marked = s.obs.views[v].weights[i] == 0.0;
      false_positive += marked && !is_gross;
      missed += !marked && is_gross;
    }
  CHECK(missed == 0);
  CHECK(false_positive == 0);  // P(|e| > 5 sigma) = 3.7e-6 per inlier
  CHECK(std::accumulate(rejected.begin(), rejected.end(), 0) == static_cast<int>(s.gross.size()));
}

TEST_CASE("sigma is the residual scale with and without contamination", "[outliers]") {
  Synthetic clean = synthetic_residuals(10, 100, 1.5, 0.0, 11);
  const auto t = robust_threshold(clean.res, clean.obs);
  REQUIRE(t.has_value());
  CHECK(t->sigma_px == Approx(1.5).epsilon(0.06));
  // weights normalise: quartering a corner's weight doubles its accepted residual
  Synthetic w = synthetic_residuals(10, 100, 1.0, 0.0, 12);
  for (auto& v : w.obs.views) std::fill(v.weights.begin(), v.weights.end(), 0.25);
  for (auto& v : w.res)
    for (auto& r : v) *r *= 2.0;
  const auto tw = robust_threshold(w.res, w.obs);
  REQUIRE(tw.has_value());
  CHECK(tw->sigma_px == Approx(1.0).epsilon(0.06));
}

TEST_CASE("noise-free residuals lose nothing to the threshold floor", "[outliers]") {
  Synthetic s = synthetic_residuals(5, 50, 1e-10, 0.0, 3);
  const auto t = robust_threshold(s.res, s.obs);
  REQUIRE(t.has_value());
  CHECK(t->threshold_px == 0.05);
  const auto rejected = mark_outliers(s.obs, s.res, t->threshold_px);
  CHECK(std::accumulate(rejected.begin(), rejected.end(), 0) == 0);
  // too few residuals: no statistics
  Synthetic tiny = synthetic_residuals(1, 7, 1.0, 0.0, 3);
  CHECK_FALSE(robust_threshold(tiny.res, tiny.obs).has_value());
}

TEST_CASE("each view keeps its best min_keep_per_view corners", "[outliers]") {
  Synthetic s = synthetic_residuals(1, 10, 0.1, 0.0, 5);
  for (int i = 0; i < 10; ++i) *s.res[0][i] = cv::Point2d(100.0 + i, 0);  // all "outliers"
  OutlierOptions o;
  o.min_keep_per_view = 6;
  const auto rejected = mark_outliers(s.obs, s.res, 1.0, o);
  CHECK(rejected[0] == 4);
  for (int i = 0; i < 10; ++i) CHECK((s.obs.views[0].weights[i] == 0.0) == (i >= 6));  // largest go first
}

TEST_CASE("solve, reject, re-solve recovers poses hidden by gross outliers", "[outliers]") {
  // A real small solve: known pin-hole K, poses by solvePnP on the inliers.
  const Board board = make_uniform_board(10, 8, 20.0, "mm");
  const cv::Matx33d K(800, 0, 639.5, 0, 800, 479.5, 0, 0, 1);
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Observations obs;
  obs.width = 10;
  obs.height = 8;
  std::vector<Pose> truth;
  std::vector<std::set<int>> gross(6);
  for (int v = 0; v < 6; ++v) {
    Pose p;
    p.rvec = cv::Vec3d(0.3 * std::sin(v), 0.25 * std::cos(v), 0.1 * v);
    p.tvec = cv::Vec3d(-90 + 10 * v, -70, 500 + 30 * v);
    truth.push_back(p);
    Calibration c;
    c.camera.K = K;
    View view;
    view.name = "v" + std::to_string(v);
    for (int i = 0; i < board.size(); ++i) {
      cv::Point2d q = *c.project_board(p, board.points[i]) + cv::Point2d(noise(rng), noise(rng));
      if (u(rng) < 0.04) {
        q += cv::Point2d(8 + 10 * u(rng), -6);
        gross[v].insert(i);
      }
      view.points.push_back(q);
      view.weights.push_back(1.0);
    }
    obs.views.push_back(view);
  }
  auto solve = [&](const Observations& o) {
    Calibration c;
    c.camera.K = K;
    for (const View& view : o.views) {
      std::vector<cv::Point3d> P;
      std::vector<cv::Point2d> q;
      for (int i = 0; i < board.size(); ++i)
        if (view.present(i)) {
          P.push_back(board.points[i]);
          q.push_back(view.points[i]);
        }
      Pose pose;
      cv::solvePnP(P, q, K, cv::noArray(), pose.rvec, pose.tvec, false, cv::SOLVEPNP_ITERATIVE);
      c.poses.push_back(pose);
    }
    return c;
  };
  auto max_t_error = [&](const Calibration& c) {
    double m = 0;
    for (int v = 0; v < 6; ++v) m = std::max(m, cv::norm(c.poses[v].tvec - truth[v].tvec));
    return m;
  };
  const Calibration plain = solve(obs);
  const Calibration robust = solve_with_outlier_rejection(board, obs, solve);
  REQUIRE(robust.per_view_outliers.size() == 6);
  for (int v = 0; v < 6; ++v) {
    INFO("view " << v);
    CHECK(robust.per_view_outliers[v] == static_cast<int>(gross[v].size()));
  }
  CHECK(max_t_error(robust) < 0.5 * max_t_error(plain));
  // The inlier set is exactly the injected one, so the result is the oracle's solve (the
  // gross corners removed by hand), down to round-off.
  Observations oracle_obs = obs;
  for (int v = 0; v < 6; ++v)
    for (int i : gross[v]) oracle_obs.views[v].weights[i] = 0.0;
  const Calibration oracle = solve(oracle_obs);
  for (int v = 0; v < 6; ++v) {
    CHECK(cv::norm(robust.poses[v].tvec - oracle.poses[v].tvec) < 1e-9);
    CHECK(cv::norm(robust.poses[v].rvec - oracle.poses[v].rvec) < 1e-12);
  }
}

#include "core/calibrate/calibrate.h"
#include "core/sim/simulate.h"

namespace {

struct Fit {
  double fx, fy, cx, cy;
  int rejected;
};

Fit fit_of(const Calibration& c) {
  int n = 0;
  for (int k : c.per_view_outliers) n += k;
  return {c.camera.K(0, 0), c.camera.K(1, 1), c.camera.K(0, 2), c.camera.K(1, 2), n};
}

}  // namespace

TEST_CASE("simulated 2 percent gross outliers: both methods recover the no-outlier result", "[outliers]") {
  const Board board = make_uniform_board(8, 6, 20.0, "mm");
  SimulationSpec spec = default_spec(Lens::Equidistant, 450, 800, 600, board);
  spec.n_images = 8;
  spec.n_test_images = 0;
  spec.noise_px = 0.3;
  spec.seed = 3;
  const Simulation clean_sim = simulate(spec);
  spec.outlier_fraction = 0.02;  // same poses and noise (separate random streams), plus outliers
  const Simulation dirty_sim = simulate(spec);
  int injected = 0;
  for (const auto& v : dirty_sim.train)
    for (unsigned char o : v.outlier) injected += o;
  REQUIRE(injected == static_cast<int>(std::lround(0.02 * 8 * 48)));
  const Observations clean = observations_of(clean_sim.train, board);
  const Observations dirty = observations_of(dirty_sim.train, board);
  for (const char* method : {"decoupled", "zhang"}) {
    CalibrateOptions o;
    o.method = method;
    const Fit c = fit_of(calibrate(board, clean, cv::Size(800, 600), o));
    const Fit d = fit_of(calibrate(board, dirty, cv::Size(800, 600), o));
    o.reject_outliers = false;
    const Fit raw = fit_of(calibrate(board, dirty, cv::Size(800, 600), o));
    INFO(method << ": truth fx 450 cx 399.5 cy 299.5 | clean fx " << c.fx << " fy " << c.fy << " cx " << c.cx
                << " cy " << c.cy << " (" << c.rejected << " rejected) | outliers fx " << d.fx << " fy " << d.fy
                << " cx " << d.cx << " cy " << d.cy << " (" << d.rejected << " rejected of " << injected
                << ") | no rejection fx " << raw.fx << " fy " << raw.fy << " cx " << raw.cx << " cy " << raw.cy);
    // every injected outlier (5..50 px) is rejected, and few inliers besides
    CHECK(d.rejected >= injected);
    CHECK(d.rejected <= injected + c.rejected + 5);
    // "the no-outlier result's noise": the RMS error of its fx fy cx cy against the truth
    // (0.3 px noise; model misfit for zhang's polynomial on a fisheye), at least 0.5 px.
    // Measured (seed 3, 8 views): decoupled clean error 0.75 px RMS, fx 450.29 -> 450.18,
    // cx 398.26 -> 398.21 (8 of 8 rejected), without rejection fx 451.9, fy 461.3;
    // zhang clean error 4.0 px RMS (cx 391.7), largest change cy 300.5 -> 301.8.
    const double noise = std::max(0.5, std::sqrt((std::pow(c.fx - 450, 2) + std::pow(c.fy - 450, 2) +
                                                  std::pow(c.cx - 399.5, 2) + std::pow(c.cy - 299.5, 2)) / 4));
    CHECK(std::abs(d.fx - c.fx) <= noise);
    CHECK(std::abs(d.fy - c.fy) <= noise);
    CHECK(std::abs(d.cx - c.cx) <= noise);
    CHECK(std::abs(d.cy - c.cy) <= noise);
    if (std::string(method) == "decoupled") {
      // and the outliers matter: without rejection the focal lengths are off by px
      CHECK(std::max(std::abs(raw.fx - c.fx), std::abs(raw.fy - c.fy)) > 3 * noise);
    }
  }
}

TEST_CASE("grid screening finds gross outliers without a camera model and spares clean fisheye views", "[outliers]") {
  const Board board = make_uniform_board(11, 8, 20.0, "mm");
  // strong distortion: equisolid fisheye, 1280x960 at fx 500 (about 130 degrees across)
  SimulationSpec spec = default_spec(Lens::Equisolid, 500, 1280, 960, board);
  spec.n_images = 10;
  spec.n_test_images = 0;
  spec.noise_px = 0.3;
  spec.seed = 4;
  Observations clean = observations_of(simulate(spec).train, board);
  const auto none = screen_grid_outliers(clean, board);
  CHECK(std::accumulate(none.begin(), none.end(), 0) == 0);
  spec.outlier_fraction = 0.03;
  const Simulation dirty_sim = simulate(spec);
  Observations dirty = observations_of(dirty_sim.train, board);
  const auto flagged = screen_grid_outliers(dirty, board);
  int injected = 0, caught = 0, false_flags = 0, big = 0, big_caught = 0;
  for (size_t v = 0; v < dirty.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i) {
      const bool is_out = dirty_sim.train[v].outlier[i] != 0;
      const bool cut = dirty.views[v].weights[i] == 0.0;
      const bool is_big = is_out && cv::norm(dirty_sim.train[v].observed[i] - dirty_sim.train[v].distorted[i]) > 15;
      big += is_big;
      big_caught += is_big && cut;
      injected += is_out;
      caught += is_out && cut;
      false_flags += cut && !is_out;
    }
  INFO("injected " << injected << " caught " << caught << " false " << false_flags << " big " << big
                    << " big caught " << big_caught);
  REQUIRE(injected == static_cast<int>(std::lround(0.03 * 10 * 88)));
  // A first aid for the grossest outliers only (moved 5..50 px): measured 19 of 26 caught,
  // every one moved by more than 15 px, and no clean corner.
  CHECK(big_caught == big);
  CHECK(caught >= injected / 2);
  CHECK(false_flags == 0);
  CHECK(std::accumulate(flagged.begin(), flagged.end(), 0) == caught + false_flags);
}

// Tests of core/constraints: each term is ~0 on exact pin-hole images of the board and > 0 on
// distorted ones; every analytic gradient matches central differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/correction/constraints.h"
#include "support/paper_synthetic.h"

using namespace decal;
using decal::testing::make_synthetic_views;

namespace {
const cv::Size kSize(640, 480);
constexpr double kFdStep = 1e-5;      // px; central differences: error ~ h^2 J''' + eps J / h
constexpr double kGradRelTol = 1e-6;  // relative to the largest gradient component

struct NamedTerm {
  unsigned mask;
  const char* name;
  double (*get)(const TermValues&);
};
const NamedTerm kTerms[] = {
    {kTermCrossRatio, "cross ratio", [](const TermValues& t) { return t.cross_ratio; }},
    {kTermStraight, "straight", [](const TermValues& t) { return t.straight; }},
    {kTermVanishing, "vanishing", [](const TermValues& t) { return t.vanishing; }},
    {kTermHorizon, "horizon", [](const TermValues& t) { return t.horizon; }},
    {kTermFocal, "focal", [](const TermValues& t) { return t.focal; }},
    {kTermAll, "total", [](const TermValues& t) { return t.total(); }},
};

// Largest |analytic - numeric| over the checked components, relative to max |analytic|.
double gradient_mismatch(const ProjectiveConstraints& c, const std::vector<double>& x, const NamedTerm& term,
                         int stride) {
  std::vector<double> g;
  c.evaluate(x, &g, term.mask);
  double gmax = 0, err = 0;
  for (double v : g) gmax = std::max(gmax, std::abs(v));
  std::vector<double> xp = x;
  for (size_t i = 0; i < x.size(); i += stride) {
    xp[i] = x[i] + kFdStep;
    const double fp = term.get(c.evaluate(xp));
    xp[i] = x[i] - kFdStep;
    const double fm = term.get(c.evaluate(xp));
    xp[i] = x[i];
    err = std::max(err, std::abs((fp - fm) / (2 * kFdStep) - g[i]));
  }
  return gmax > 0 ? err / gmax : err;
}

Board board_11x15() { return make_uniform_board(11, 15, 20.0, "mm"); }
}  // namespace

TEST_CASE("paper constraints vanish on exact pin-hole images and not on distorted ones", "[paper]") {
  const Board board = board_11x15();
  for (double f : {750.0, 250.0}) {
    const auto views = make_synthetic_views(board, kSize, f, 4, 7);
    const ProjectiveConstraints ideal(board, views.ideal, kSize);
    const ProjectiveConstraints dist(board, views.distorted, kSize);
    const TermValues t0 = ideal.evaluate(ideal.pack(views.ideal));
    const TermValues t1 = dist.evaluate(dist.pack(views.distorted));
    INFO("f = " << f);
    CHECK(ideal.focal_pairs() >= 6);  // a pair whose vanishing point is far is left out
    for (const auto& term : kTerms) {
      INFO(term.name << ": exact " << term.get(t0) << ", distorted " << term.get(t1));
      CHECK(term.get(t0) < 1e-12 * std::max(1.0, term.get(t1)));
      CHECK(term.get(t1) > 1e-3);
    }
    // the vanishing-point focal length of exact images is the true one (eq. 19-20)
    const auto focal = ideal.focal_from_vanishing_points(ideal.pack(views.ideal));
    REQUIRE(focal);
    CHECK((*focal)[0] == Approx(f).epsilon(1e-8));
    CHECK((*focal)[1] == Approx(f).epsilon(1e-8));
    const auto equal = ideal.focal_from_vanishing_points(ideal.pack(views.ideal), true);
    REQUIRE(equal);
    CHECK((*equal)[0] == Approx(f).epsilon(1e-8));
    CHECK((*equal)[1] == (*equal)[0]);
  }
}

TEST_CASE("paper constraint gradients match central differences", "[paper]") {
  const Board board = board_11x15();
  for (unsigned seed : {1u, 2u}) {
    const double f = seed == 1 ? 250.0 : 600.0;
    auto views = make_synthetic_views(board, kSize, f, 3, seed, 0.5);
    const ProjectiveConstraints c(board, views.distorted, kSize, ConstraintOptions{f, 20, seed == 2});
    const std::vector<double> x = c.pack(views.distorted);
    for (const auto& term : kTerms) {
      INFO("seed " << seed << " term " << term.name);
      CHECK(gradient_mismatch(c, x, term, 7) < kGradRelTol);
    }
  }
}

TEST_CASE("paper constraints with missing corners use the lines that remain", "[paper]") {
  const Board board = board_11x15();
  auto views = make_synthetic_views(board, kSize, 400, 3, 5);
  std::mt19937 rng(3);
  for (auto* obs : {&views.ideal, &views.distorted})
    for (auto& v : obs->views) {
      rng.seed(11);
      for (int i = 0; i < board.size(); ++i)
        if (rng() % 7 == 0) v.weights[i] = 0;
      for (int c = 0; c < 11; ++c) v.weights[board.index(0, c)] = 0;  // a whole row missing
    }
  const ProjectiveConstraints full(board, make_synthetic_views(board, kSize, 400, 3, 5).ideal, kSize);
  const ProjectiveConstraints ideal(board, views.ideal, kSize);
  const ProjectiveConstraints dist(board, views.distorted, kSize);
  CHECK(ideal.lines() < full.lines());
  CHECK(ideal.quadruples() < full.quadruples());
  const TermValues t0 = ideal.evaluate(ideal.pack(views.ideal));
  CHECK(t0.total() < 1e-12);
  // a missing corner's coordinates do not matter
  std::vector<double> x = dist.pack(views.distorted), g;
  const double j = dist.evaluate(x, &g).total();
  CHECK(g[2 * board.index(0, 3)] == 0.0);
  x[2 * board.index(0, 3)] += 100;
  CHECK(dist.evaluate(x).total() == j);
  for (const auto& term : kTerms) {
    INFO("term " << term.name);
    CHECK(gradient_mismatch(dist, x, term, 5) < kGradRelTol);
  }
}

TEST_CASE("paper cross ratio works on a non-uniform board", "[paper]") {
  // columns at x = 0, 10, 25, 45, 70 ... (growing gaps), rows uniform
  Board board = make_uniform_board(6, 5, 10.0, "mm");
  const double xs[6] = {0, 10, 25, 45, 70, 100};
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) board.points[board.index(r, c)].x = xs[c];
  board.spacing = 0;
  const auto views = make_synthetic_views(board, kSize, 500, 3, 9, 0.0, 35, 50);
  const ProjectiveConstraints ideal(board, views.ideal, kSize);
  const TermValues t = ideal.evaluate(ideal.pack(views.ideal));
  CHECK(t.cross_ratio < 1e-16);
  CHECK(t.total() < 1e-12);
  // diagonals of a non-uniform grid are not straight on the board: no diagonal pair, the
  // row/column pair remains
  CHECK(ideal.focal_pairs() >= 1);
  CHECK(ideal.lines() == 3 * (5 + 6));
  const auto focal = ideal.focal_from_vanishing_points(ideal.pack(views.ideal));
  REQUIRE(focal);
  CHECK((*focal)[0] == Approx(500).epsilon(1e-6));
}

TEST_CASE("paper constraints flag fronto-parallel views as degenerate", "[paper]") {
  const Board board = board_11x15();
  auto views = make_synthetic_views(board, kSize, 400, 3, 4);
  const auto flat = make_synthetic_views(board, kSize, 400, 1, 4, 0.0, 0.0, 0.5);  // tilt < 0.5 deg
  views.ideal.views.push_back(flat.ideal.views[0]);
  const ProjectiveConstraints c(board, views.ideal, kSize);
  REQUIRE(c.degenerate_views().size() == 4);
  CHECK_FALSE(c.degenerate_views()[0]);
  CHECK(c.degenerate_views()[3]);
  CHECK(c.focal_pairs() == 6);
  // the homogeneous vanishing points keep J_VP and J_HL exact for it
  CHECK(c.evaluate(c.pack(views.ideal)).total() < 1e-12);
}

// J separates into per-view terms once phi is fixed (core/correction/constraints.h evaluate_view): at
// phi = fitted_phi(x) the per-view values and gradients add up to evaluate()'s (J_FL's
// gradient through the fit of phi vanishes by the envelope theorem), and evaluate_view's own
// gradient matches central differences for any fixed phi.
TEST_CASE("paper constraints split into per-view terms at the fitted phi", "[paper]") {
  const Board board = board_11x15();
  const auto views = make_synthetic_views(board, kSize, 250, 4, 3, 0.5);
  const ProjectiveConstraints c(board, views.distorted, kSize, ConstraintOptions{250, 20, false});
  const std::vector<double> x = c.pack(views.distorted);
  std::vector<double> g;
  const TermValues all = c.evaluate(x, &g);
  const auto phi = c.fitted_phi(x);
  REQUIRE(phi);
  REQUIRE(c.focal_pairs() >= 4);
  const auto f = c.focal_from_vanishing_points(x);
  REQUIRE(f);
  CHECK((*f)[0] == Approx(250 / std::sqrt((*phi)[0])).epsilon(1e-12));
  CHECK((*f)[1] == Approx(250 / std::sqrt((*phi)[1])).epsilon(1e-12));
  const size_t n2 = 2 * board.size();
  TermValues sum;
  double gmax = 0, gerr = 0;
  for (size_t v = 0; v < views.distorted.views.size(); ++v) {
    const std::vector<double> xv(x.begin() + v * n2, x.begin() + (v + 1) * n2);
    std::vector<double> gv;
    const TermValues t = c.evaluate_view(static_cast<int>(v), xv, phi, &gv);
    sum.cross_ratio += t.cross_ratio;
    sum.straight += t.straight;
    sum.vanishing += t.vanishing;
    sum.horizon += t.horizon;
    sum.focal += t.focal;
    for (size_t k = 0; k < n2; ++k) {
      gmax = std::max(gmax, std::abs(g[v * n2 + k]));
      gerr = std::max(gerr, std::abs(gv[k] - g[v * n2 + k]));
    }
    // without phi J_FL is left out, the other terms unchanged
    const TermValues none = c.evaluate_view(static_cast<int>(v), xv, std::nullopt);
    CHECK(none.focal == 0.0);
    CHECK(none.straight == t.straight);
    CHECK(none.cross_ratio == t.cross_ratio);
  }
  CHECK(all.focal > 1);
  for (const auto& term : kTerms) {
    INFO(term.name << ": whole " << term.get(all) << ", sum of views " << term.get(sum));
    CHECK(term.get(sum) == Approx(term.get(all)).epsilon(1e-12));
  }
  CHECK(gerr < 1e-9 * gmax);

  // evaluate_view's gradient with phi held fixed away from the fit
  const cv::Vec2d phi_off((*phi)[0] * 1.1, (*phi)[1] * 0.95);
  for (int v : {0, 2}) {
    const std::vector<double> xv(x.begin() + v * n2, x.begin() + (v + 1) * n2);
    for (const auto& term : kTerms) {
      std::vector<double> gv;
      c.evaluate_view(v, xv, phi_off, &gv, term.mask);
      double vmax = 0, err = 0;
      for (double d : gv) vmax = std::max(vmax, std::abs(d));
      std::vector<double> xp = xv;
      for (size_t i = 0; i < xv.size(); i += 3) {
        xp[i] = xv[i] + kFdStep;
        const double fp = term.get(c.evaluate_view(v, xp, phi_off));
        xp[i] = xv[i] - kFdStep;
        const double fm = term.get(c.evaluate_view(v, xp, phi_off));
        xp[i] = xv[i];
        err = std::max(err, std::abs((fp - fm) / (2 * kFdStep) - gv[i]));
      }
      INFO("view " << v << " term " << term.name);
      CHECK(err < kGradRelTol * vmax);
    }
  }
  CHECK_THROWS(c.evaluate_view(4, std::vector<double>(n2), phi));
  CHECK_THROWS(c.evaluate_view(0, std::vector<double>(n2 - 2), phi));
}

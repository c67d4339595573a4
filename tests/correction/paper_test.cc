// Tests of core/correction_paper: J decreases, the CAI corners are held, exact pin-hole images
// stay put, degenerate (fronto-parallel) views are handled.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <nlopt.hpp>

#include "core/correction/paper.h"
#include "core/error.h"
#include "support/paper_synthetic.h"

using namespace decal;
using decal::testing::make_synthetic_views;

namespace {
const cv::Size kSize(640, 480);
Board board_9x7() { return make_uniform_board(9, 7, 20.0, "mm"); }

double rms_to(const Observations& a, const Observations& b) {
  double s = 0;
  int n = 0;
  for (size_t v = 0; v < a.views.size(); ++v)
    for (size_t i = 0; i < a.views[v].points.size(); ++i) {
      const cv::Point2d d = a.views[v].points[i] - b.views[v].points[i];
      s += d.dot(d);
      ++n;
    }
  return std::sqrt(s / n);
}
}  // namespace

TEST_CASE("paper correction lowers J and holds the CAI corners", "[paper]") {
  const Board board = board_9x7();
  const double f = 300;
  const auto views = make_synthetic_views(board, kSize, f, 5, 21, 0.1);
  PaperCorrectionOptions opt;
  opt.focal_px = f;
  const PaperCorrection r = correct_paper(board, views.distorted, kSize, opt);
  CHECK(r.stats.kind == "paper");
  CHECK(r.stats.cai_radius_px == Approx(f * std::tan(25 * CV_PI / 180)));
  CHECK(r.stats.cai_points + r.stats.moved_points == 5 * board.size());
  CHECK(r.stats.moved_points > 50);
  CHECK(r.stats.iterations > 10);
  CHECK(r.stats.objective_before == Approx(r.before.total()));
  CHECK(r.stats.objective_after < 0.2 * r.stats.objective_before);
  CHECK(r.after.straight < 0.2 * r.before.straight);
  CHECK(r.focal_estimated == false);
  const cv::Point2d c((kSize.width - 1) / 2.0, (kSize.height - 1) / 2.0);
  int held = 0, moved = 0;
  for (size_t v = 0; v < views.distorted.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i) {
      const cv::Point2d q = views.distorted.views[v].points[i];
      const cv::Point2d d = r.corrected.views[v].points[i] - q;
      if (std::hypot(q.x - c.x, q.y - c.y) < r.stats.cai_radius_px) {
        ++held;
        CHECK(d.x == 0.0);
        CHECK(d.y == 0.0);
      } else if (std::hypot(d.x, d.y) > 0.5) {
        ++moved;
      }
    }
  CHECK(held == r.stats.cai_points);
  CHECK(moved > r.stats.moved_points / 2);
  // the outer corners come closer to their pin-hole positions
  CHECK(rms_to(r.corrected, views.ideal) < 0.8 * rms_to(views.distorted, views.ideal));
}

TEST_CASE("paper correction leaves exact pin-hole images unchanged and finds their focal length", "[paper]") {
  const Board board = board_9x7();
  const auto views = make_synthetic_views(board, kSize, 350, 5, 22);
  const PaperCorrection r = correct_paper(board, views.ideal, kSize);
  REQUIRE(r.focal_estimated);
  CHECK(r.focal_px[0] == Approx(350).epsilon(1e-6));
  CHECK(r.focal_px[1] == Approx(350).epsilon(1e-6));
  CHECK(r.stats.objective_before < 1e-12);
  CHECK(rms_to(r.corrected, views.ideal) < 1e-6);
}

TEST_CASE("paper correction excludes fronto-parallel views from J_FL and fails when all are", "[paper]") {
  const Board board = board_9x7();
  auto views = make_synthetic_views(board, kSize, 300, 4, 23, 0.1);
  const auto flat = make_synthetic_views(board, kSize, 300, 3, 24, 0.1, 0.0, 0.3);
  views.distorted.views.push_back(flat.distorted.views[0]);
  PaperCorrectionOptions opt;
  opt.focal_px = 300;
  const PaperCorrection r = correct_paper(board, views.distorted, kSize, opt);
  REQUIRE(r.degenerate_views.size() == 1);
  CHECK(r.degenerate_views[0] == 4);
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find(flat.distorted.views[0].name) != std::string::npos;
  CHECK(warned);
  CHECK(r.stats.objective_after < r.stats.objective_before);
  CHECK_THROWS_AS(correct_paper(board, flat.distorted, kSize, opt), NumericalError);
  CHECK_THROWS_AS(correct_paper(board, flat.distorted, kSize), NumericalError);
}

TEST_CASE("paper correction rejects bad options", "[paper]") {
  const Board board = board_9x7();
  const auto views = make_synthetic_views(board, kSize, 300, 3, 25);
  PaperCorrectionOptions opt;
  opt.cai_deg = 95;
  CHECK_THROWS_AS(correct_paper(board, views.distorted, kSize, opt), InputError);
  opt.cai_deg = 25;
  opt.focal_px = -3;
  CHECK_THROWS_AS(correct_paper(board, views.distorted, kSize, opt), InputError);
}

TEST_CASE("paper correction estimates the focal length from the central corners of distorted views", "[paper]") {
  // all corners of these strongly distorted views give a focal length far too long; the
  // central ones are nearly rectilinear (core/correction/paper.h step 1)
  const Board board = make_uniform_board(11, 15, 20.0, "mm");
  const double f = 300;
  const auto views = make_synthetic_views(board, kSize, f, 6, 26, 0.1, 25, 50);
  const ProjectiveConstraints all(board, views.distorted, kSize);
  const auto f_all = all.focal_from_vanishing_points(all.pack(views.distorted), true);
  const PaperCorrection r = correct_paper(board, views.distorted, kSize);
  REQUIRE(r.focal_estimated);
  INFO("all corners: " << (f_all ? (*f_all)[0] : -1.0) << ", estimate " << r.focal_px[0] << " " << r.focal_px[1]);
  CHECK(std::abs(std::sqrt(r.focal_px[0] * r.focal_px[1]) / f - 1) < 0.05);
  if (f_all) CHECK(std::abs(std::sqrt(r.focal_px[0] * r.focal_px[1]) - f) < std::abs((*f_all)[0] - f));
}

namespace {
// The former method, for comparison: one L-BFGS over the moved corners of all views at once,
// on the whole J (phi fitted inside J_FL at every evaluation).
struct Joint {
  const ProjectiveConstraints* c;
  std::vector<double> x, g;
  std::vector<int> free;
};
double joint_objective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  auto* p = static_cast<Joint*>(data);
  for (size_t k = 0; k < z.size(); ++k) p->x[p->free[k]] = z[k];
  const double j = p->c->evaluate(p->x, grad.empty() ? nullptr : &p->g).total();
  for (size_t k = 0; k < grad.size(); ++k) grad[k] = p->g[p->free[k]];
  return j;
}
Observations joint_correction(const Board& board, const Observations& obs, double f, double ftol) {
  const ProjectiveConstraints c(board, obs, kSize, ConstraintOptions{f, 20, false});
  Joint p{&c, c.pack(obs), {}, {}};
  const double tan_cai = std::tan(25 * CV_PI / 180);
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i) {
      const cv::Point2d y = obs.views[v].points[i] - c.centre();
      if (std::hypot(y.x, y.y) / f < tan_cai) continue;
      p.free.push_back(2 * (static_cast<int>(v) * board.size() + i));
      p.free.push_back(2 * (static_cast<int>(v) * board.size() + i) + 1);
    }
  std::vector<double> z(p.free.size());
  for (size_t k = 0; k < z.size(); ++k) z[k] = p.x[p.free[k]];
  nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(z.size()));
  opt.set_min_objective(joint_objective, &p);
  opt.set_ftol_rel(ftol);
  opt.set_maxeval(100000);
  double j = 0;
  try {
    opt.optimize(z, j);
  } catch (const nlopt::roundoff_limited&) {
  }
  for (size_t k = 0; k < z.size(); ++k) p.x[p.free[k]] = z[k];
  Observations out = obs;
  c.unpack(p.x, &out);
  return out;
}
}  // namespace

// The per-view solves with phi refitted between rounds (core/correction/paper.h step 3) reach
// the minimum of the same J as one L-BFGS over all views, on views that the CAI anchors.
TEST_CASE("paper correction per view reaches the joint minimum of J", "[paper]") {
  const Board board = board_9x7();
  const double f = 300;
  const auto views = make_synthetic_views(board, kSize, f, 4, 31, 0.1);
  PaperCorrectionOptions opt;
  opt.focal_px = f;
  opt.ftol_rel = 1e-12;
  opt.coupling_ftol = 1e-12;
  opt.coupling_rounds = 50;
  const PaperCorrection r = correct_paper(board, views.distorted, kSize, opt);
  const Observations joint = joint_correction(board, views.distorted, f, 1e-12);
  const ProjectiveConstraints c(board, views.distorted, kSize, ConstraintOptions{f, 20, false});
  const double j_joint = c.evaluate(c.pack(joint)).total();
  INFO("J: detected " << r.stats.objective_before << ", per view " << r.stats.objective_after << " ("
                      << r.coupling_rounds << " rounds), joint " << j_joint << "; corrected points apart by "
                      << rms_to(r.corrected, joint) << " px RMS, moved by " << rms_to(r.corrected, views.distorted));
  CHECK(r.stats.objective_after < 0.2 * r.stats.objective_before);
  CHECK(r.stats.objective_after == Approx(j_joint).epsilon(1e-6));
  CHECK(rms_to(r.corrected, joint) < 0.002);
  CHECK(rms_to(r.corrected, views.distorted) > 10);
  // the default stopping rules stop near it
  PaperCorrectionOptions loose;
  loose.focal_px = f;
  const PaperCorrection d = correct_paper(board, views.distorted, kSize, loose);
  INFO("defaults: J " << d.stats.objective_after << " (" << d.coupling_rounds << " rounds, " << d.stats.iterations
                      << " evaluations), " << rms_to(d.corrected, joint) << " px RMS from the joint minimum");
  const Observations joint_loose = joint_correction(board, views.distorted, f, loose.ftol_rel);
  INFO("the joint L-BFGS with the same ftol_rel: J " << c.evaluate(c.pack(joint_loose)).total() << ", "
                                                      << rms_to(joint_loose, joint) << " px RMS from the minimum");
  // measured: J 3280.2 vs 3274.6, 0.99 px RMS from the minimum; the joint L-BFGS with the
  // same ftol_rel: J 3281.5, 1.37 px (J is nearly flat along homographies of weakly anchored views)
  CHECK(d.stats.objective_after < 1.005 * j_joint);
  CHECK(d.stats.objective_after <= c.evaluate(c.pack(joint_loose)).total());
  CHECK(rms_to(d.corrected, joint) < 1.2);
  CHECK(rms_to(d.corrected, joint) < rms_to(joint_loose, joint));
}

// Linear in the number of views. One round (phi from the given focal length) solves each
// view alone: the same views twice take exactly twice the evaluations and give the same
// corrected points. Later rounds refit phi over all views, which with every pair twice is the
// same up to rounding; L-BFGS amplifies that rounding along the nearly flat directions of J
// (homographies of weakly anchored views, measured up to 4 px apart), so there only the work
// and J are compared.
TEST_CASE("paper correction work is linear in the number of views", "[paper]") {
  const Board board = board_9x7();
  const auto views = make_synthetic_views(board, kSize, 300, 4, 32, 0.1);
  Observations twice = views.distorted;
  for (const View& v : views.distorted.views) twice.views.push_back(v);
  PaperCorrectionOptions opt;
  opt.focal_px = 300;
  opt.coupling_ftol = 0;  // a fixed number of rounds (the stopping test is a threshold)
  opt.coupling_rounds = 1;
  const PaperCorrection one = correct_paper(board, views.distorted, kSize, opt);
  const PaperCorrection two = correct_paper(board, twice, kSize, opt);
  CHECK(one.stats.iterations > 100);
  CHECK(two.stats.iterations == 2 * one.stats.iterations);
  CHECK(two.stats.moved_points == 2 * one.stats.moved_points);
  CHECK(two.after.straight == Approx(2 * one.after.straight).epsilon(1e-12));
  double worst = 0;
  for (size_t v = 0; v < twice.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      worst = std::max(worst, cv::norm(two.corrected.views[v].points[i] -
                                       one.corrected.views[v % views.distorted.views.size()].points[i]));
  CHECK(worst == 0.0);

  opt.coupling_rounds = 4;
  const PaperCorrection one4 = correct_paper(board, views.distorted, kSize, opt);
  const PaperCorrection two4 = correct_paper(board, twice, kSize, opt);
  INFO("4 rounds: evaluations " << one4.stats.iterations << " and " << two4.stats.iterations << ", J "
                                << one4.stats.objective_after << " and " << two4.stats.objective_after);
  CHECK(std::abs(two4.stats.iterations - 2 * one4.stats.iterations) <= 0.1 * one4.stats.iterations);
  CHECK(two4.stats.objective_after == Approx(2 * one4.stats.objective_after).epsilon(0.005));
}

// The rounds never raise J, and the per-term report adds up (iterations = evaluations summed).
TEST_CASE("paper correction rounds lower J monotonically", "[paper]") {
  const Board board = board_9x7();
  const auto views = make_synthetic_views(board, kSize, 300, 4, 31, 0.1);
  PaperCorrectionOptions opt;
  opt.focal_px = 300;
  opt.coupling_ftol = 0;
  double last = std::numeric_limits<double>::infinity();
  int last_evaluations = 0;
  for (int rounds : {1, 2, 3, 6}) {
    opt.coupling_rounds = rounds;
    const PaperCorrection r = correct_paper(board, views.distorted, kSize, opt);
    INFO("rounds " << rounds << ": J " << r.stats.objective_after << ", " << r.stop_reason);
    CHECK(r.coupling_rounds == rounds);
    CHECK(r.stats.objective_after <= last);
    CHECK(r.stats.iterations > last_evaluations);
    CHECK(r.stats.objective_after == Approx(r.after.total()));
    CHECK(r.stop_reason.find(std::to_string(rounds) + " round") == 0);
    last = r.stats.objective_after;
    last_evaluations = r.stats.iterations;
  }
}

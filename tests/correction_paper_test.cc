// Tests of core/correction_paper: J decreases, the CAI corners are held, exact pin-hole images
// stay put, degenerate (fronto-parallel) views are handled.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/correction_paper.h"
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
  // central ones are nearly rectilinear (core/correction_paper.h step 1)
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

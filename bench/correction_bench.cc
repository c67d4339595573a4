// correction_bench: accuracy and speed of the paper correction (core/correction/paper.h), with
// the projective correction (core/correction/projective.h, default options) side by side, on
// `decal simulate` data (core/sim/simulate.h: 640x480, 11x15 board of 19.8 mm, principal point and
// distortion centre at the image centre).
//
//   correction_bench accuracy [SEEDS [FOCAL_ROUNDS]]   markdown table, mean (max) over seeds
//                                       1..SEEDS (default 5); FOCAL_ROUNDS as in PaperCorrectionOptions
//   correction_bench speed              CPU time of the paper correction of 15, 60, 240 views
//   correction_bench focal [SEEDS]      the projective correction's J_FL regulariser
//                                       (ProjectiveOptions::focal_weight w = 0, 1, 10): sim
//                                       error (<= 65 deg), fitted f = sqrt(phi), CPU time per
//                                       correction, mean (max) over seeds 1..SEEDS (default 5);
//                                       the last cases put the principal point 5 px and 33 px
//                                       (the accuracy table's set-up) from the distortion centre (J_FL
//                                       assumes them equal)
//
// Accuracy: corrected corners q_o vs the simulator's ideal pin-hole corners K [R t] p, over
// the corners of the 15 training views with incidence <= 65 deg (the ideal position of a
// corner near 90 deg is far outside the image and would dominate any RMS; "all" = every corner):
//   raw  = RMS |q_o - q_ideal|;
//   anchored views = raw over the views with >= 10 CAI corners (the others are fixed only up
//          to a homography by J, §III-G: their correction floats);
//   sim  = the same after the one similarity q -> a q + b (a complex: scale and rotation about
//          the image, b a translation), fitted by least squares over all corners of all views:
//          the freedom the corrections' gauge leaves (the undistorted image is defined up to the
//          focal scale, §III-F of the paper; both corrections fix scale 1 and the centre, so
//          sim ~ raw when the gauge holds).
// Speed: CPU time of the process (one thread), stereographic f = 250, sigma = 0.1, seed 1,
// estimated focal length; evaluations (of one view's J_v each, summed over views and rounds)
// per view and time per view show linearity.
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "core/correction/paper.h"
#include "core/correction/projective.h"
#include "core/error.h"
#include "core/sim/ideal_errors.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// pp_offset: 0 = principal point and distortion centre at the image centre; 1 = the
// principal point 5 px off (3, 4); 2 = the accuracy table's set-up, pp (318, 243), centre (295, 267): 33 px.
Simulation simulated(Lens lens, double f, double sigma, unsigned seed, int views, int pp_offset = 0) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  SimulationSpec spec = default_spec(lens, f, 640, 480, board);
  if (pp_offset == 1) spec.principal_point += cv::Point2d(3, 4);
  if (pp_offset == 2) {
    spec.principal_point = {318, 243};
    spec.distortion_centre = {295, 267};
  }
  spec.noise_px = sigma;
  spec.seed = seed;
  spec.n_images = views;
  spec.n_test_images = 0;
  return simulate(spec);
}

struct Stat {
  double sum = 0, max = 0;
  int n = 0;
  void add(double v) {
    sum += v;
    max = std::max(max, v);
    ++n;
  }
  std::string text() const {
    if (n == 0) return "-";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g (%.3g)", sum / n, max);
    return buf;
  }
};

constexpr double kMaxDeg = 65;  // incidence limit of the accuracy figures
constexpr int kAnchored = 10;   // a view with at least this many CAI corners is "anchored"

int accuracy(int seeds, int focal_rounds) {
  struct Case {
    Lens lens;
    double f, sigma;
  };
  const std::vector<Case> cases = {
      {Lens::Stereographic, 750, 0}, {Lens::Stereographic, 750, 0.1}, {Lens::Stereographic, 750, 0.5},
      {Lens::Stereographic, 250, 0}, {Lens::Stereographic, 250, 0.1}, {Lens::Stereographic, 250, 0.5},
      {Lens::Equidistant, 200, 0.1}, {Lens::Equisolid, 320, 0.1},
  };
  std::printf("| lens | f | sigma | corners > 65 deg | detected raw | paper raw | paper sim | paper sim all | "
              "paper raw anchored views | anchored views | paper f | paper moved | paper CPU s | projective raw | "
              "projective sim |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  for (const Case& c : cases) {
    Stat p_anchor, p_anchor_views, p_raw, p_sim, p_all, p_f, p_moved, p_t, q_raw, q_sim, d_raw, beyond;
    int focal_given = 0;
    for (int s = 1; s <= seeds; ++s) {
      const Simulation sim = simulated(c.lens, c.f, c.sigma, static_cast<unsigned>(s), 15);
      const Observations obs = observations_of(sim.train, board);
      d_raw.add(ideal_errors(obs, sim, kMaxDeg).raw);
      {
        int n_beyond = 0;
        const double tan_max = std::tan(kMaxDeg * CV_PI / 180);
        for (const auto& v : sim.train)
          for (const auto& q : v.ideal) n_beyond += cv::norm(q - sim.spec.principal_point) / c.f > tan_max;
        beyond.add(n_beyond);
      }
      try {
        PaperCorrectionOptions opt;
        opt.focal_rounds = focal_rounds;
        double t0 = cpu_seconds();
        PaperCorrection r;
        try {
          r = correct_paper(board, obs, cv::Size(640, 480), opt);
        } catch (const NumericalError& e) {  // the focal estimate failed: give the true one
          std::fprintf(stderr, "paper %s f=%g sigma=%g seed %d: %s -> rerun with --focal %g\n",
                       lens_name(c.lens).c_str(), c.f, c.sigma, s, e.what(), c.f);
          ++focal_given;
          opt.focal_px = c.f;
          t0 = cpu_seconds();
          r = correct_paper(board, obs, cv::Size(640, 480), opt);
        }
        p_t.add(cpu_seconds() - t0);
        const IdealErrors e = ideal_errors(r.corrected, sim, kMaxDeg);
        p_raw.add(e.raw);
        p_sim.add(e.sim);
        p_all.add(ideal_errors(r.corrected, sim).sim);
        std::vector<bool> anchored(obs.views.size());
        int n_anchored = 0;
        for (size_t v = 0; v < obs.views.size(); ++v) {
          int held = 0;
          for (int i = 0; i < board.size(); ++i) held += r.corrected.views[v].points[i] == obs.views[v].points[i];
          anchored[v] = held >= kAnchored;
          n_anchored += anchored[v];
        }
        p_anchor_views.add(n_anchored);
        if (n_anchored) p_anchor.add(ideal_errors(r.corrected, sim, kMaxDeg, &anchored).raw);
        p_f.add(std::sqrt(r.focal_px[0] * r.focal_px[1]));
        p_moved.add(r.stats.moved_points);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "paper %s f=%g sigma=%g seed %d: %s\n", lens_name(c.lens).c_str(), c.f, c.sigma, s,
                     e.what());
      }
      try {
        ProjectiveOptions po;
        const ProjectiveCorrection r = correct_projective(board, obs, cv::Size(640, 480), po);
        const IdealErrors e = ideal_errors(r.corrected, sim, kMaxDeg);
        q_raw.add(e.raw);
        q_sim.add(e.sim);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "projective %s f=%g sigma=%g seed %d: %s\n", lens_name(c.lens).c_str(), c.f, c.sigma,
                     s, e.what());
      }
    }
    const std::string note = focal_given ? " f given in " + std::to_string(focal_given) + " runs" : "";
    std::printf("| %s | %g | %g | %s | %s | %s | %s | %s | %s | %s | %s%s | %s | %s | %s | %s |\n",
                lens_name(c.lens).c_str(), c.f, c.sigma, beyond.text().c_str(), d_raw.text().c_str(),
                p_raw.text().c_str(), p_sim.text().c_str(), p_all.text().c_str(), p_anchor.text().c_str(),
                p_anchor_views.text().c_str(), p_f.text().c_str(), note.c_str(), p_moved.text().c_str(), p_t.text().c_str(),
                q_raw.text().c_str(), q_sim.text().c_str());
    std::fflush(stdout);
  }
  return 0;
}

int focal(int seeds) {
  struct Case {
    Lens lens;
    double f, sigma;
    int offset;
  };
  const std::vector<Case> cases = {{Lens::Stereographic, 250, 0.1, 0}, {Lens::Stereographic, 250, 0.5, 0},
                                   {Lens::Equisolid, 320, 0.1, 0},     {Lens::Stereographic, 250, 0.1, 1},
                                   {Lens::Stereographic, 250, 0.1, 2}};
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  std::printf("| lens | f | sigma | pp - centre | w | sim px | fitted f px | abs f error %% | J_FL views excluded | "
              "CPU ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases)
    for (double w : {0.0, 1.0, 10.0}) {
      Stat sim_e, fit_f, f_err, excl, t;
      for (int s = 1; s <= seeds; ++s) {
        const Simulation sim = simulated(c.lens, c.f, c.sigma, static_cast<unsigned>(s), 15, c.offset);
        const Observations obs = observations_of(sim.train, board);
        try {
          ProjectiveOptions po;
          po.focal_weight = w;
          const double t0 = cpu_seconds();
          const ProjectiveCorrection r = correct_projective(board, obs, cv::Size(640, 480), po);
          t.add(1e3 * (cpu_seconds() - t0));
          sim_e.add(ideal_errors(r.corrected, sim, kMaxDeg).sim);
          if (r.focal_px) {
            fit_f.add(*r.focal_px);
            f_err.add(100 * std::abs(*r.focal_px - c.f) / c.f);
          }
          if (w > 0) excl.add(static_cast<double>(r.focal_degenerate_views.size()));
        } catch (const std::exception& e) {
          std::fprintf(stderr, "projective %s f=%g sigma=%g w=%g seed %d: %s\n", lens_name(c.lens).c_str(), c.f,
                       c.sigma, w, s, e.what());
        }
      }
      std::printf("| %s | %g | %g | %s | %g | %s | %s | %s | %s | %s |\n", lens_name(c.lens).c_str(), c.f, c.sigma,
                  c.offset == 0 ? "0" : c.offset == 1 ? "5 px" : "33 px", w, sim_e.text().c_str(), fit_f.text().c_str(),
                  f_err.text().c_str(), excl.text().c_str(), t.text().c_str());
      std::fflush(stdout);
    }
  return 0;
}

int speed() {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  std::printf("| views | corners | moved | rounds | evaluations (one view's J each) | evaluations / view | CPU s | "
              "ms / view | us / evaluation |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int views : {15, 60, 240}) {
    const Simulation sim = simulated(Lens::Stereographic, 250, 0.1, 1, views);
    const Observations obs = observations_of(sim.train, board);
    const double t0 = cpu_seconds();
    const PaperCorrection r = correct_paper(board, obs, cv::Size(640, 480));
    const double t = cpu_seconds() - t0;
    std::printf("| %d | %d | %d | %d | %d | %.0f | %.3f | %.2f | %.1f |\n", views, views * board.size(),
                r.stats.moved_points, r.coupling_rounds, r.stats.iterations,
                static_cast<double>(r.stats.iterations) / views, t, 1e3 * t / views, 1e6 * t / r.stats.iterations);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string mode = argc > 1 ? argv[1] : "";
  try {
    if (mode == "accuracy")
      return accuracy(argc > 2 ? std::atoi(argv[2]) : 5, argc > 3 ? std::atoi(argv[3]) : PaperCorrectionOptions().focal_rounds);
    if (mode == "speed") return speed();
    if (mode == "focal") return focal(argc > 2 ? std::atoi(argv[2]) : 5);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "correction_bench: %s\n", e.what());
    return 3;
  }
  std::fprintf(stderr, "usage: correction_bench accuracy [SEEDS [FOCAL_ROUNDS]] | speed | focal [SEEDS]\n");
  return 2;
}

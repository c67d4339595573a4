// correction_bench: accuracy and speed of the paper correction (core/correction_paper.h), with
// the projective correction (core/correction_projective.h, default options) side by side, on
// `decal simulate` data (core/simulate.h: 640x480, 11x15 board of 19.8 mm, principal point and
// distortion centre at the image centre).
//
//   correction_bench accuracy [SEEDS]   markdown table, mean (max) over seeds 1..SEEDS (default 5)
//   correction_bench speed              CPU time of the paper correction of 15, 60, 240 views
//
// Accuracy: corrected corners q_o vs the simulator's ideal pin-hole corners K [R t] p.
//   raw  = RMS |q_o - q_ideal| over all corners of the 15 training views;
//   sim  = the same after the one similarity q -> a q + b (a complex: scale and rotation about
//          the image, b a translation), fitted by least squares over all corners of all views:
//          the freedom the corrections' gauge leaves (the undistorted image is defined up to the
//          focal scale, §III-F of the paper; both corrections fix scale 1 and the centre, so
//          sim ~ raw when the gauge holds).
// Speed: CPU time of the process (one thread), stereographic f = 250, sigma = 0.1, seed 1,
// estimated focal length; evaluations of J and time per evaluation per view show linearity.
#include <complex>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "core/correction_paper.h"
#include "core/correction_projective.h"
#include "core/error.h"
#include "core/simulate.h"

using namespace decal;

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

struct Errors {
  double raw = 0, sim = 0;
};

Errors errors(const Observations& corrected, const std::vector<SimulatedView>& truth) {
  using C = std::complex<double>;
  std::vector<C> w, z;
  for (size_t v = 0; v < truth.size(); ++v)
    for (size_t i = 0; i < truth[v].ideal.size(); ++i) {
      if (!corrected.views[v].present(static_cast<int>(i))) continue;
      w.emplace_back(corrected.views[v].points[i].x, corrected.views[v].points[i].y);
      z.emplace_back(truth[v].ideal[i].x, truth[v].ideal[i].y);
    }
  C wm = 0, zm = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    wm += w[k];
    zm += z[k];
  }
  wm /= static_cast<double>(w.size());
  zm /= static_cast<double>(w.size());
  C num = 0;
  double den = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    num += std::conj(w[k] - wm) * (z[k] - zm);
    den += std::norm(w[k] - wm);
  }
  const C a = num / den, b = zm - a * wm;
  Errors e;
  for (size_t k = 0; k < w.size(); ++k) {
    e.raw += std::norm(w[k] - z[k]);
    e.sim += std::norm(a * w[k] + b - z[k]);
  }
  e.raw = std::sqrt(e.raw / w.size());
  e.sim = std::sqrt(e.sim / w.size());
  return e;
}

Simulation simulated(Lens lens, double f, double sigma, unsigned seed, int views) {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  SimulationSpec spec = default_spec(lens, f, 640, 480, board);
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

int accuracy(int seeds) {
  struct Case {
    Lens lens;
    double f, sigma;
  };
  const std::vector<Case> cases = {
      {Lens::Stereographic, 750, 0}, {Lens::Stereographic, 750, 0.1}, {Lens::Stereographic, 750, 0.5},
      {Lens::Stereographic, 250, 0}, {Lens::Stereographic, 250, 0.1}, {Lens::Stereographic, 250, 0.5},
      {Lens::Equidistant, 200, 0.1}, {Lens::Equisolid, 320, 0.1},
  };
  std::printf("| lens | f | sigma | paper raw | paper sim | paper f est | paper moved | paper s | "
              "projective raw | projective sim | detected raw |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  for (const Case& c : cases) {
    Stat p_raw, p_sim, p_f, p_moved, p_t, q_raw, q_sim, d_raw;
    int failures = 0;
    for (int s = 1; s <= seeds; ++s) {
      const Simulation sim = simulated(c.lens, c.f, c.sigma, static_cast<unsigned>(s), 15);
      const Observations obs = observations_of(sim.train, board);
      d_raw.add(errors(obs, sim.train).raw);
      try {
        const double t0 = cpu_seconds();
        const PaperCorrection r = correct_paper(board, obs, cv::Size(640, 480));
        p_t.add(cpu_seconds() - t0);
        const Errors e = errors(r.corrected, sim.train);
        p_raw.add(e.raw);
        p_sim.add(e.sim);
        p_f.add(std::sqrt(r.focal_px[0] * r.focal_px[1]));
        p_moved.add(r.stats.moved_points);
      } catch (const std::exception& e) {
        ++failures;
        std::fprintf(stderr, "paper %s f=%g sigma=%g seed %d: %s\n", lens_name(c.lens).c_str(), c.f, c.sigma, s,
                     e.what());
      }
      try {
        ProjectiveOptions po;
        const ProjectiveCorrection r = correct_projective(board, obs, cv::Size(640, 480), po);
        const Errors e = errors(r.corrected, sim.train);
        q_raw.add(e.raw);
        q_sim.add(e.sim);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "projective %s f=%g sigma=%g seed %d: %s\n", lens_name(c.lens).c_str(), c.f, c.sigma,
                     s, e.what());
      }
    }
    std::printf("| %s | %g | %g | %s | %s | %s | %s | %s | %s | %s | %s |%s\n", lens_name(c.lens).c_str(), c.f,
                c.sigma, p_raw.text().c_str(), p_sim.text().c_str(), p_f.text().c_str(), p_moved.text().c_str(),
                p_t.text().c_str(), q_raw.text().c_str(), q_sim.text().c_str(), d_raw.text().c_str(),
                failures ? (" paper failed " + std::to_string(failures)).c_str() : "");
    std::fflush(stdout);
  }
  return 0;
}

int speed() {
  const Board board = make_uniform_board(11, 15, 19.8, "mm");
  std::printf("| views | corners | moved | evaluations | CPU s | ms / evaluation | us / evaluation / view |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int views : {15, 60, 240}) {
    const Simulation sim = simulated(Lens::Stereographic, 250, 0.1, 1, views);
    const Observations obs = observations_of(sim.train, board);
    const double t0 = cpu_seconds();
    const PaperCorrection r = correct_paper(board, obs, cv::Size(640, 480));
    const double t = cpu_seconds() - t0;
    std::printf("| %d | %d | %d | %d | %.3f | %.3f | %.2f |\n", views, views * board.size(), r.stats.moved_points,
                r.stats.iterations, t, 1e3 * t / r.stats.iterations, 1e6 * t / r.stats.iterations / views);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string mode = argc > 1 ? argv[1] : "";
  try {
    if (mode == "accuracy") return accuracy(argc > 2 ? std::atoi(argv[2]) : 5);
    if (mode == "speed") return speed();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "correction_bench: %s\n", e.what());
    return 3;
  }
  std::fprintf(stderr, "usage: correction_bench accuracy [SEEDS] | speed\n");
  return 2;
}

// projective_correction_speed: CPU time of the projective correction
// (core/correction/projective.h) on `decal simulate` data (stereographic f = 750, 640x480,
// 11x15 board, sigma = 0.1 px, distortion centre 23 px from the principal point, seed 1)
// with 15, 60 and 240 views: the default (BIC over 1-3 division coefficients, i.e. three
// corrections) and one fixed coefficient count, to show the time is linear in the views.
//
//   projective_correction_speed [REPS]     (default 3; the median CPU time is printed)
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <vector>

#include "core/correction/projective.h"
#include "core/sim/simulate.h"

using namespace decal;

static double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const Board b = make_uniform_board(11, 15, 19.8, "mm");
  std::printf("| views | corners | default (BIC 1-3) ms | 1 coefficient ms | 2 coefficients ms | per view (2 coeff.) ms |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int views : {15, 60, 240}) {
    SimulationSpec s = default_spec(Lens::Stereographic, 750, 640, 480, b);
    s.principal_point = {318, 243};
    s.distortion_centre = {295, 267};
    s.noise_px = 0.1;
    s.n_images = views;
    s.n_test_images = 1;
    const Simulation sim = simulate(s);
    const Observations obs = observations_of(sim.train, b);
    double t[3];
    int k = 0;
    for (int terms : {0, 1, 2}) {
      std::vector<double> times;
      for (int r = 0; r < reps; ++r) {
        ProjectiveOptions o;
        o.terms = terms;
        const double t0 = cpu_seconds();
        correct_projective(b, obs, {640, 480}, o);
        times.push_back(cpu_seconds() - t0);
      }
      std::sort(times.begin(), times.end());
      t[k++] = 1e3 * times[times.size() / 2];
    }
    std::printf("| %d | %d | %.1f | %.1f | %.1f | %.2f |\n", views, views * b.size(), t[0], t[1], t[2], t[2] / views);
  }
  return 0;
}

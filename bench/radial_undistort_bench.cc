// Micro-benchmark of point undistortion on the same 1e5 pixels of a 640x480 imager:
//   analytic poly-r-r2 (Ma-Chen-Moore cubic, paper 2 eq. 12-16; Table II model #3)
//   iterative poly-r2-r4 (safeguarded Newton; Table II model #1)
//   cv::undistortPoints with the same poly-r2-r4 (OpenCV k1 k2), TermCriteria(COUNT+EPS, 100, 1e-12),
//   and with OpenCV's default (5 fixed iterations) for reference.
// Prints ns/point, ratios, and the worst round-trip error |distort(undistort(q)) - q| in px.
// Usage: radial_undistort_bench [N=100000] [repeats=5]   (best of `repeats` runs)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include "core/camera/calibration.h"
#include "core/camera/radial_poly.h"

using namespace decal;

namespace {
double best_seconds(int repeats, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// Worst |K distort(x) - q| over the points.
double worst_round_trip(const cv::Matx33d& K, const DistortionModel& m, const std::vector<cv::Point2d>& q,
                        const std::vector<cv::Point2d>& x) {
  double worst = 0;
  for (size_t i = 0; i < q.size(); ++i) worst = std::max(worst, cv::norm(apply_K(K, *m.distort(x[i])) - q[i]));
  return worst;
}
}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const int n = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 639), V(0, 479);
  std::vector<cv::Point2d> q(n);
  for (auto& p : q) p = {U(rng), V(rng)};

  // Table II #3 and #1 (no skew, so that cv::undistortPoints sees the same camera).
  const cv::Matx33d K3(833.6623, 0, 303.9771, 0, 833.6982, 206.5520, 0, 0, 1);
  const cv::Matx33d K1(832.5010, 0, 303.9584, 0, 832.5309, 206.5879, 0, 0, 1);
  PolyRR2Model m3;
  m3.set_params({-0.0215, -0.1565});
  PolyR2R4Model m1;
  m1.set_params({-0.2286, 0.1903});

  std::vector<cv::Point2d> x3(n), x1(n), xcv(n), xcv5(n);
  const double t_analytic = best_seconds(repeats, [&] {
    for (int i = 0; i < n; ++i) x3[i] = *m3.undistort(apply_K_inverse(K3, q[i]));
  });
  const double t_newton = best_seconds(repeats, [&] {
    for (int i = 0; i < n; ++i) x1[i] = *m1.undistort(apply_K_inverse(K1, q[i]));
  });
  const std::vector<double> cvk = {-0.2286, 0.1903, 0, 0, 0};
  const double t_cv = best_seconds(repeats, [&] {
    cv::undistortPoints(q, xcv, K1, cvk, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  });
  const double t_cv5 = best_seconds(repeats, [&] { cv::undistortPoints(q, xcv5, K1, cvk); });

  const double e3 = worst_round_trip(K3, m3, q, x3), e1 = worst_round_trip(K1, m1, q, x1);
  const double ecv = worst_round_trip(K1, m1, q, xcv), ecv5 = worst_round_trip(K1, m1, q, xcv5);
  const double ns = 1e9 / n;
  std::printf("points: %d (640x480 uniform), best of %d runs, 1 thread\n", n, repeats);
  std::printf("%-44s %10s %10s %14s\n", "method", "ns/point", "ratio", "worst err px");
  std::printf("%-44s %10.1f %10.2f %14.3g\n", "poly-r-r2 analytic (Ma-Chen-Moore)", t_analytic * ns, 1.0, e3);
  std::printf("%-44s %10.1f %10.2f %14.3g\n", "poly-r2-r4 Newton (decal)", t_newton * ns, t_newton / t_analytic, e1);
  std::printf("%-44s %10.1f %10.2f %14.3g\n", "cv::undistortPoints TermCriteria(100, 1e-12)", t_cv * ns,
              t_cv / t_analytic, ecv);
  std::printf("%-44s %10.1f %10.2f %14.3g\n", "cv::undistortPoints default (5 iterations)", t_cv5 * ns,
              t_cv5 / t_analytic, ecv5);
  return 0;
}

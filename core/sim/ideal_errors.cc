#include "core/sim/ideal_errors.h"

#include <cmath>
#include <complex>

#include <opencv2/core.hpp>

namespace decal {

IdealErrors ideal_errors(const Observations& corrected, const Simulation& sim, double max_deg,
                         const std::vector<bool>* use_view) {
  using C = std::complex<double>;
  const auto& truth = sim.train;
  const double tan_max = max_deg < 90 ? std::tan(max_deg * CV_PI / 180) : 1e300;
  std::vector<C> w, z;
  for (size_t v = 0; v < truth.size(); ++v)
    for (size_t i = 0; i < truth[v].ideal.size(); ++i) {
      if (use_view && !(*use_view)[v]) continue;
      if (!corrected.views[v].present(static_cast<int>(i))) continue;
      if (!std::isfinite(truth[v].ideal[i].x)) continue;  // behind the pin-hole plane
      const cv::Point2d m = truth[v].ideal[i] - sim.spec.principal_point;
      if (std::hypot(m.x / sim.spec.fx, m.y / sim.spec.fy) > tan_max) continue;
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
  IdealErrors e;
  for (size_t k = 0; k < w.size(); ++k) {
    e.raw += std::norm(w[k] - z[k]);
    e.sim += std::norm(a * w[k] + b - z[k]);
  }
  e.raw = std::sqrt(e.raw / w.size());
  e.sim = std::sqrt(e.sim / w.size());
  return e;
}

}  // namespace decal

#include "core/calibrate/fit_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <Eigen/Dense>

#include "core/calibrate/outliers.h"
#include "core/error.h"

namespace decal {

std::optional<CornerNoise> corner_noise(const Board& board, const Observations& obs) {
  // The design of the 4x4 patch in board-index offsets: the 10 monomials of degree <= 3 in
  // u, v. The same for every patch, so its residual maker R = I - X (X^T X)^-1 X^T is
  // computed once; E|R z|^2 = (16 - 10) sigma^2 per axis.
  constexpr int kSide = 4, kN = kSide * kSide, kDof = kN - 10;
  Eigen::Matrix<double, kN, 10> X;
  for (int k = 0; k < kN; ++k) {
    const double u = k % kSide - 1.5, v = k / kSide - 1.5;
    X.row(k) << 1, u, v, u * u, u * v, v * v, u * u * u, u * u * v, u * v * v, v * v * v;
  }
  const Eigen::Matrix<double, kN, kN> R =
      Eigen::Matrix<double, kN, kN>::Identity() - X * (X.transpose() * X).inverse() * X.transpose();
  std::vector<double> per_patch;  // mean squared residual per axis and degree of freedom
  const int W = board.width, Hh = board.height;
  for (const auto& view : obs.views)
    for (int r = 0; r + kSide <= Hh; ++r)
      for (int c = 0; c + kSide <= W; ++c) {
        Eigen::Matrix<double, kN, 1> zx, zy;
        bool complete = true;
        for (int k = 0; k < kN && complete; ++k) {
          const int i = (r + k / kSide) * W + (c + k % kSide);
          complete = view.present(i);
          if (complete) zx[k] = view.points[i].x, zy[k] = view.points[i].y;
        }
        if (!complete) continue;
        per_patch.push_back(((R * zx).squaredNorm() + (R * zy).squaredNorm()) / (2.0 * kDof));
      }
  if (per_patch.size() < 20) return std::nullopt;
  // The median patch, not the mean: a few bad detections must not raise the noise level
  // that judges the fit. For Gaussian noise the median of chi^2_12 / 12 is 0.9450 of its mean.
  std::nth_element(per_patch.begin(), per_patch.begin() + per_patch.size() / 2, per_patch.end());
  CornerNoise n;
  n.sigma_px = std::sqrt(per_patch[per_patch.size() / 2] / 0.9450);
  n.patches = static_cast<int>(per_patch.size());
  return n;
}

double median_residual_px(const Calibration& cal, const Board& board, const Observations& obs) {
  std::vector<double> e;
  const Residuals r = reprojection_residuals(cal, board, obs);
  for (const auto& view : r)
    for (const auto& q : view)
      if (q) e.push_back(std::hypot(q->x, q->y));
  if (e.empty()) return 0;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

void refuse_unfollowed(const Calibration& cal, const Board& board, const Observations& obs) {
  const auto noise = corner_noise(board, obs);
  if (!noise) return;
  // A few gross outliers raise the RMS but not the median; a model that misses the lens
  // raises both. The median of |e| of 2-D Gaussian noise is sqrt(2 ln 2) sigma.
  const double median = median_residual_px(cal, board, obs);
  const double limit = std::max(kRmsPerNoise * std::sqrt(2.0 * std::log(2.0)) * noise->sigma_px, kMinRmsPx);
  if (median <= limit) return;
  std::vector<size_t> order(cal.per_view_rms.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cal.per_view_rms[a] > cal.per_view_rms[b]; });
  std::string worst;
  for (size_t k = 0; k < std::min<size_t>(3, order.size()); ++k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.2f px", cal.per_view_rms[order[k]]);
    const std::string name = order[k] < cal.image_names.size() ? cal.image_names[order[k]] : "view " + std::to_string(order[k]);
    worst += (k ? "," : "") + std::string(" ") + name + buf;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "median residual %.3f px (RMS %.3f) is %.1fx what the corners' noise gives (%.3f px per axis, "
                "from %d 4x4 patches)",
                median, cal.rms, median / (std::sqrt(2.0 * std::log(2.0)) * noise->sigma_px), noise->sigma_px,
                noise->patches);
  throw NumericalError("model " + (cal.camera.distortion ? cal.camera.distortion->name() : std::string("none")) +
                       " does not follow the corners: " + buf + "; worst views:" + worst);
}

}  // namespace decal

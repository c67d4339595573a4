#include "core/calibrate/outliers.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

namespace {

constexpr double kMadToSigma = 1.482602218505602;  // 1 / Phi^-1(3/4)
constexpr size_t kMinResiduals = 8;

// Median by nth_element on a copy (upper median for even counts; deterministic).
double median_of(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  return v[mid];
}

double normalised_norm(const cv::Point2d& e, double weight) { return std::sqrt(weight) * cv::norm(e); }

}  // namespace

Residuals reprojection_residuals(const Calibration& cal, const Board& board, const Observations& obs) {
  // Pose of each view: by index when the calibration kept every view, else by image name
  // (a method may drop degenerate views); a view without a pose gets no residuals.
  std::vector<const Pose*> pose_of(obs.views.size(), nullptr);
  if (cal.poses.size() == obs.views.size()) {
    for (size_t v = 0; v < obs.views.size(); ++v) pose_of[v] = &cal.poses[v];
  } else if (cal.image_names.size() == cal.poses.size()) {
    std::map<std::string, const Pose*> by_name;
    for (size_t k = 0; k < cal.poses.size(); ++k) by_name.emplace(cal.image_names[k], &cal.poses[k]);
    for (size_t v = 0; v < obs.views.size(); ++v) {
      auto it = by_name.find(obs.views[v].name);
      if (it != by_name.end()) pose_of[v] = it->second;
    }
  } else {
    throw NumericalError("outlier rejection: " + std::to_string(cal.poses.size()) + " poses for " +
                         std::to_string(obs.views.size()) + " views and no image names to match them");
  }
  Residuals out(obs.views.size());
  for (size_t v = 0; v < obs.views.size(); ++v) {
    const View& view = obs.views[v];
    out[v].resize(view.points.size());
    if (!pose_of[v]) continue;
    const auto projected = cal.project_board_points(*pose_of[v], board.points);
    for (size_t i = 0; i < view.points.size(); ++i) {
      if (!view.present(static_cast<int>(i))) continue;
      if (const auto& q = projected[i]) out[v][i] = view.points[i] - *q;
    }
  }
  return out;
}

std::optional<OutlierThreshold> robust_threshold(const Residuals& residuals, const Observations& obs,
                                                 const OutlierOptions& options) {
  std::vector<double> z;
  for (size_t v = 0; v < residuals.size(); ++v)
    for (size_t i = 0; i < residuals[v].size(); ++i)
      if (residuals[v][i] && obs.views[v].weights[i] > 0) {
        const double s = std::sqrt(obs.views[v].weights[i]);
        z.push_back(s * residuals[v][i]->x);
        z.push_back(s * residuals[v][i]->y);
      }
  if (z.size() < 2 * kMinResiduals) return std::nullopt;
  const double m = median_of(z);
  for (double& x : z) x = std::abs(x - m);
  OutlierThreshold t;
  t.sigma_px = kMadToSigma * median_of(std::move(z));
  t.threshold_px = std::max(options.k_sigma * t.sigma_px, options.min_threshold_px);
  return t;
}

std::vector<int> mark_outliers(Observations& obs, const Residuals& residuals, double threshold_px,
                               const OutlierOptions& options) {
  std::vector<int> rejected(obs.views.size(), 0);
  for (size_t v = 0; v < obs.views.size(); ++v) {
    View& view = obs.views[v];
    // present corners with a residual, largest normalised residual first
    std::vector<std::pair<double, size_t>> ranked;
    int present = 0;
    for (size_t i = 0; i < view.points.size(); ++i) {
      if (!view.present(static_cast<int>(i))) continue;
      ++present;
      if (residuals[v][i]) ranked.emplace_back(normalised_norm(*residuals[v][i], view.weights[i]), i);
    }
    std::sort(ranked.begin(), ranked.end(),
              [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    for (const auto& [r, i] : ranked) {
      if (r <= threshold_px || present <= options.min_keep_per_view) break;
      view.weights[i] = 0.0;
      --present;
      ++rejected[v];
    }
  }
  return rejected;
}

std::vector<int> screen_grid_outliers(Observations& obs, const Board& board, const GridScreenOptions& options) {
  constexpr int kHalf = 2;         // 5 x 5 window
  constexpr int kMinNeighbours = 9;  // 6 coefficients per coordinate, some redundancy
  constexpr double kRayleighMedian = 1.1774100225154747;  // sqrt(2 ln 2)
  std::vector<int> flagged(obs.views.size(), 0);
  for (size_t v = 0; v < obs.views.size(); ++v) {
    View& view = obs.views[v];
    for (;;) {
      std::vector<std::pair<double, int>> err;  // (prediction error, corner)
      for (int r = 0; r < board.height; ++r)
        for (int c = 0; c < board.width; ++c) {
          const int i = board.index(r, c);
          if (!view.present(i)) continue;
          // quadratic in board coordinates about the corner, fitted to its neighbours
          const cv::Point3d& P = board.points[i];
          std::vector<cv::Point2d> dst;
          std::vector<cv::Vec<double, 6>> rows;
          double scale = 0;
          for (int rr = std::max(0, r - kHalf); rr <= std::min(board.height - 1, r + kHalf); ++rr)
            for (int cc = std::max(0, c - kHalf); cc <= std::min(board.width - 1, c + kHalf); ++cc)
              scale = std::max(scale, cv::norm(board.points[board.index(rr, cc)] - P));
          if (!(scale > 0)) continue;
          for (int rr = std::max(0, r - kHalf); rr <= std::min(board.height - 1, r + kHalf); ++rr)
            for (int cc = std::max(0, c - kHalf); cc <= std::min(board.width - 1, c + kHalf); ++cc) {
              const int j = board.index(rr, cc);
              if (j == i || !view.present(j)) continue;
              const double x = (board.points[j].x - P.x) / scale, y = (board.points[j].y - P.y) / scale;
              rows.push_back({1.0, x, y, x * x, x * y, y * y});
              dst.push_back(view.points[j]);
            }
          if (static_cast<int>(rows.size()) < kMinNeighbours) continue;
          cv::Mat A(static_cast<int>(rows.size()), 6, CV_64F), b(static_cast<int>(rows.size()), 2, CV_64F), X;
          for (size_t k = 0; k < rows.size(); ++k) {
            for (int m = 0; m < 6; ++m) A.at<double>(static_cast<int>(k), m) = rows[k][m];
            b.at<double>(static_cast<int>(k), 0) = dst[k].x;
            b.at<double>(static_cast<int>(k), 1) = dst[k].y;
          }
          const cv::Mat AtA = A.t() * A;
          cv::Mat AtA_inv;
          if (cv::invert(AtA, AtA_inv, cv::DECOMP_SVD) == 0) continue;
          X = AtA_inv * (A.t() * b);
          // The prediction at the corner is the constant term; its noise is the corner's own
          // plus the fit's, (1 + [(A^T A)^-1]_00) times the per-point variance: extrapolating
          // at the board's edge amplifies noise, so the error is divided by that factor.
          const double amplification = std::sqrt(1.0 + AtA_inv.at<double>(0, 0));
          err.emplace_back(cv::norm(view.points[i] - cv::Point2d(X.at<double>(0, 0), X.at<double>(0, 1))) /
                               amplification, i);
        }
      if (err.size() < 8) break;
      std::vector<double> e;
      for (const auto& x : err) e.push_back(x.first);
      const double threshold = std::max(options.min_px, options.k * median_of(e) / kRayleighMedian);
      const auto worst = std::max_element(err.begin(), err.end(), [](const auto& a, const auto& b) {
        return a.first < b.first || (a.first == b.first && a.second > b.second);
      });
      if (worst->first <= threshold) break;
      view.weights[worst->second] = 0.0;
      ++flagged[v];
    }
  }
  return flagged;
}

Calibration solve_with_outlier_rejection(const Board& board, const Observations& obs,
                                         const std::function<Calibration(const Observations&)>& solve,
                                         const OutlierOptions& options) {
  // Each round judges every original corner against the latest solution, so a corner that
  // looked bad only because of a solution spoilt by outliers is admitted again.
  Observations inliers = obs;
  std::vector<int> rejected(obs.views.size(), 0);
  Calibration cal;
  try {
    cal = solve(inliers);
  } catch (const NumericalError&) {
    // A method whose start breaks on gross outliers: screen them model-free, try once more.
    rejected = screen_grid_outliers(inliers, board);
    if (std::accumulate(rejected.begin(), rejected.end(), 0) == 0) throw;
    cal = solve(inliers);
  }
  for (int round = 0; round < options.max_rounds; ++round) {
    const Residuals res = reprojection_residuals(cal, board, obs);
    const auto t = robust_threshold(res, obs, options);
    if (!t) break;
    Observations trial = obs;
    const std::vector<int> now = mark_outliers(trial, res, t->threshold_px, options);
    bool same = true;
    for (size_t v = 0; v < obs.views.size() && same; ++v) same = trial.views[v].weights == inliers.views[v].weights;
    if (same) break;
    inliers = std::move(trial);
    rejected = now;
    cal = solve(inliers);
  }
  cal.per_view_outliers = rejected;
  return cal;
}

}  // namespace decal

#include "core/pinhole/equidistant_start.h"

#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/block_arrow_lm.h"
#include "core/solve/refine_lm.h"

namespace decal {

namespace {

constexpr double kMaxThetaForPnP = 85.0 * M_PI / 180.0;
constexpr double kTruncatePx = 20.0;
constexpr double kMaxThetaForModel = 80.0 * M_PI / 180.0;
constexpr double kMaxThetaForLaw = 170.0 * M_PI / 180.0;  // the widest span the model's law is fitted over

struct Candidate {
  double cost = std::numeric_limits<double>::infinity();
  std::vector<Pose> poses;
};

cv::Point2d project_equidistant(double f, const cv::Point2d& c, const cv::Vec3d& X) {
  const double rxy = std::hypot(X[0], X[1]);
  if (rxy == 0) return c;
  const double r = f * std::atan2(rxy, X[2]);
  return {c.x + r * X[0] / rxy, c.y + r * X[1] / rxy};
}

Candidate score(double f, const cv::Point2d& c, const Board& board, const Observations& obs) {
  Candidate out;
  double cost = 0;
  for (const auto& view : obs.views) {
    std::vector<cv::Point3d> P;
    std::vector<cv::Point2d> x;
    for (int j = 0; j < board.size(); ++j) {
      if (!view.present(j)) continue;
      const cv::Point2d d = view.points[j] - c;
      const double rho = std::hypot(d.x, d.y), theta = rho / f;
      if (theta > kMaxThetaForPnP) continue;
      const double s = rho > 0 ? std::tan(theta) / rho : 1.0 / f;
      P.push_back(board.points[j]);
      x.push_back(d * s);
    }
    if (P.size() < 4) return {};
    cv::Vec3d rvec, tvec;
    bool ok = false;
    try {
      ok = cv::solvePnP(P, x, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE) ||
           cv::solvePnP(P, x, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok || !std::isfinite(cv::norm(rvec)) || !std::isfinite(cv::norm(tvec))) return {};
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    for (int j = 0; j < board.size(); ++j) {
      if (!view.present(j)) continue;
      const cv::Point3d& p = board.points[j];
      const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + tvec;
      const cv::Point2d e = project_equidistant(f, c, X) - view.points[j];
      cost += std::min(e.dot(e), kTruncatePx * kTruncatePx);
    }
    out.poses.push_back({rvec, tvec});
  }
  out.cost = cost;
  return out;
}

// Golden section on t in [a, b] of cost(t), one evaluation per iteration after the first two (the
// interior point kept is the next iteration's other one); keeps the best candidate seen in
// `best` / `best_t`.
template <class F>
void golden(double a, double b, int iterations, F cost, Candidate& best, double& best_t) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  Candidate c1 = cost(x1), c2 = cost(x2);
  for (int it = 0;; ++it) {
    if (c1.cost < best.cost) best = c1, best_t = x1;
    if (c2.cost < best.cost) best = c2, best_t = x2;
    if (it + 1 >= iterations) return;
    if (c1.cost < c2.cost) {  // the minimum is in [a, x2]: x1 becomes its upper interior point
      b = x2;
      x2 = x1, c2 = std::move(c1);
      x1 = b - g * (b - a);
      c1 = cost(x1);
    } else {
      a = x1;
      x1 = x2, c1 = std::move(c2);
      x2 = a + g * (b - a);
      c2 = cost(x2);
    }
  }
}

// The model's parameters p and a focal scale s whose law s |m|(theta; p) best approximates the
// equidistant |m| = theta over (0, theta_top], in least squares over evenly spaced angles:
// Levenberg-Marquardt from the model's default parameters and s = 1 (a step that leaves the
// model's domain at any angle is refused). The scale is free because a law's slope on the axis
// need not be 1 (the double sphere's is 1 / (1 + xi)). Sets the parameters, returns s. A model
// whose default law is the equidistant one (kannala-brandt at k = 0) is left there exactly, s = 1.
double fit_equidistant_law(DistortionModel& model, double theta_top) {
  model.set_params(make_distortion_model(model.name(), {}, model.domain())->params());
  constexpr int kSamples = 32;
  const int np = static_cast<int>(model.params().size());
  // x = (s, p); one block of residuals s |m|(theta_i) - theta_i (the ray in the x-z plane:
  // m = (|m|, 0)) with their Jacobian w.r.t. x
  const auto trial = model.clone();
  const DistortionModel* d = trial.get();
  BlockArrowProblem prob;
  prob.n_shared = 1 + np;
  prob.block_sizes = {0};
  prob.admissible = [](const Eigen::VectorXd& x) { return x.allFinite() && x[0] > 0; };
  prob.residuals = [&](int, const Eigen::VectorXd& x, const Eigen::VectorXd&, Eigen::VectorXd& r, Eigen::MatrixXd* J,
                       Eigen::MatrixXd*) {
    trial->set_params(std::vector<double>(x.data() + 1, x.data() + 1 + np));
    r.resize(kSamples);
    if (J) J->resize(kSamples, 1 + np);
    Matrix2Xd Jp;
    for (int i = 0; i < kSamples; ++i) {
      const double t = theta_top * (i + 1) / kSamples;
      const auto m = d->project_ray_with_jacobians({std::sin(t), 0, std::cos(t)}, nullptr, J ? &Jp : nullptr);
      if (!m) return false;  // a law that leaves the model's domain at some angle is refused
      r[i] = x[0] * m->x - t;
      if (J) {
        (*J)(i, 0) = m->x;
        J->row(i).tail(np) = x[0] * Jp.row(0);
      }
    }
    return true;
  };
  Eigen::VectorXd x(1 + np);
  x[0] = 1.0;
  for (int k = 0; k < np; ++k) x[1 + k] = model.params()[k];
  std::vector<Eigen::VectorXd> none(1);
  double cost = 0;
  // the default law cannot hold the span: the rounds will do
  if (!block_arrow_cost(prob, x, none, cost, nullptr, nullptr)) return 1.0;
  LmSettings lm;
  lm.relative_tolerance = 1e-14;
  lm.damping = LmSettings::Damping::MarquardtFloor;
  lm.damping_down = lm.damping_up = lm.damping_up_bad = 10;
  lm.max_damping = 1e12;
  lm.max_tries = 40;
  if (cost > 0) solve_block_arrow(prob, x, none, lm, &cost);
  model.set_params(std::vector<double>(x.data() + 1, x.data() + 1 + np));
  return x[0];
}


// Every k-th view, at most kSearchViews of them: f and the principal point are searched on
// these (each score is a PnP per view), the poses of every view come from the final score.
constexpr size_t kSearchViews = 8;
Observations search_views(const Observations& obs) {
  if (obs.views.size() <= kSearchViews) return obs;
  Observations sub = obs;
  sub.views.clear();
  const size_t k = (obs.views.size() + kSearchViews - 1) / kSearchViews;
  for (size_t v = 0; v < obs.views.size(); v += k) sub.views.push_back(obs.views[v]);
  return sub;
}

// f and the principal point (c in and out) of the equidistant law: the grid, then golden section
// on log f, cx, cy in turn; scored on `obs`. The best candidate, cost infinite when none.
Candidate search_focal(const Board& board, const Observations& obs, cv::Size image_size, cv::Point2d& c,
                       double& log_f) {
  const double half_diagonal = 0.5 * std::hypot(image_size.width, image_size.height);
  const int n_grid = 14;
  Candidate best;
  std::vector<double> grid(n_grid);
  for (int i = 0; i < n_grid; ++i) {
    const double theta_edge = (20.0 + 100.0 * i / (n_grid - 1)) * M_PI / 180.0;
    grid[i] = std::log(half_diagonal / theta_edge);
    Candidate cand = score(std::exp(grid[i]), c, board, obs);
    if (cand.cost < best.cost) {
      best = std::move(cand);
      log_f = grid[i];
    }
  }
  if (!std::isfinite(best.cost)) return best;
  // then coordinate descent: log f between the grid neighbours, the principal point within 10 %
  // of the image of the centre (it aliases with the poses, so each coordinate alone)
  const double step = std::abs(grid[1] - grid[0]);
  const double span_x = 0.1 * image_size.width, span_y = 0.1 * image_size.height;
  golden(log_f - step, log_f + step, 9, [&](double t) { return score(std::exp(t), c, board, obs); }, best, log_f);
  golden(c.x - span_x, c.x + span_x, 8, [&](double t) { return score(std::exp(log_f), {t, c.y}, board, obs); },
         best, c.x);
  golden(c.y - span_y, c.y + span_y, 8, [&](double t) { return score(std::exp(log_f), {c.x, t}, board, obs); },
         best, c.y);
  return best;
}

}  // namespace

ZhangInit equidistant_start(const Board& board, const Observations& obs, cv::Size image_size, DistortionModel& model) {
  const cv::Point2d centre((image_size.width - 1) / 2.0, (image_size.height - 1) / 2.0);
  cv::Point2d c = centre;
  double log_f = 0;
  // on a subset of the views; their choice must give every view a pose, else the search again on all
  Candidate best = search_focal(board, search_views(obs), image_size, c, log_f);
  if (std::isfinite(best.cost) && obs.views.size() > kSearchViews) best = score(std::exp(log_f), c, board, obs);
  if (!std::isfinite(best.cost) && obs.views.size() > kSearchViews) {
    c = centre;
    best = search_focal(board, obs, image_size, c, log_f);
  }
  if (!std::isfinite(best.cost))
    throw NumericalError("equidistant start: no focal length gives every view a pose (too few corners within 85 "
                         "degrees of the axis)");
  const double f = std::exp(log_f);
  ZhangInit init;
  init.K = cv::Matx33d(f, 0, c.x, 0, f, c.y, 0, 0, 1);
  init.poses = std::move(best.poses);
  // The model's law fitted to the equidistant one over the angles the corners span, then refined
  // loosely on the corners the start puts within kMaxThetaForModel: near 90 degrees the start's law
  // may put a corner past what the model can hold, and the full refinement that follows needs every
  // corner inside it.
  double theta_top = 0;
  for (const auto& view : obs.views)
    for (int j = 0; j < board.size(); ++j)
      if (view.present(j)) theta_top = std::max(theta_top, std::hypot(view.points[j].x - c.x, view.points[j].y - c.y) / f);
  const double scale = fit_equidistant_law(model, std::min(theta_top, kMaxThetaForLaw));
  if (scale != 1.0) {
    init.K(0, 0) *= scale;
    init.K(1, 1) *= scale;
  }
  LmOptions lo;
  lo.fix_skew = true;
  lo.max_iterations = 30;
  lo.cost_tolerance = 1e-8;
  const DistortionModel* diff = &model;
  // Rounds: the corners within 80 degrees first, then those the refined model can hold, until
  // it holds all (or 4 rounds; the full refinement then names a corner it cannot).
  for (int round = 0; round < 4; ++round) {
    Observations inner = obs;
    bool all = true;
    for (size_t v = 0; v < inner.views.size(); ++v) {
      cv::Matx33d R;
      cv::Rodrigues(init.poses[v].rvec, R);
      for (int j = 0; j < board.size(); ++j) {
        if (!obs.views[v].present(j)) continue;
        const cv::Point3d& p = board.points[j];
        const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + init.poses[v].tvec;
        const bool held = diff && diff->project_ray_with_jacobians({X[0], X[1], X[2]}, nullptr, nullptr);
        const bool inside = round > 0 || std::atan2(std::hypot(X[0], X[1]), X[2]) <= kMaxThetaForModel;
        all = all && held;
        if (!held || !inside) inner.views[v].weights[j] = 0.0;
      }
    }
    if (all && round > 0) break;
    refine_lm(board, inner, init.K, &model, init.poses, lo);
  }
  return init;
}

}  // namespace decal

#include "core/solve/refine_lm.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/solve/block_arrow_lm.h"
#include "core/solve/scaled_inverse.h"

namespace decal {

namespace {
using Mat2X = IntrinsicsJacobian;
using Mat26 = Eigen::Matrix<double, 2, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Problem = BlockArrowProblemT<6>;

Eigen::Matrix3d skew3(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return S;
}

int num_model_params(const DistortionModel* model) {
  return model ? static_cast<int>(model->params().size()) : 0;
}

// The camera (K, model) that the refinement projects through; it does not own the model,
// which the caller owns and the refinement updates in place.
Camera camera_of(const cv::Matx33d& K, const DistortionModel* model) {
  Camera c;
  c.K = K;
  c.distortion = std::shared_ptr<DistortionModel>(std::shared_ptr<DistortionModel>(), const_cast<DistortionModel*>(model));
  return c;
}

// Callers project every corner of a view in turn: the last rotation matrix is kept rather
// than one cv::Rodrigues per point (it was a quarter of a calibration's time).
class RotationCache {
 public:
  const cv::Matx33d& of(const cv::Vec3d& rvec) const {
    if (!(rvec == rvec_)) {
      cv::Rodrigues(rvec, R_);
      rvec_ = rvec;
    }
    return R_;
  }

 private:
  mutable cv::Vec3d rvec_{std::numeric_limits<double>::quiet_NaN(), 0, 0};
  mutable cv::Matx33d R_;
};

// sigma^2-free covariance of the free intrinsics from S: directions with an eigenvalue below 1e-12
// of the largest (scaled to unit diagonal) are those the views leave free (numerically singular:
// a parameter that moves no corner, or two that move them identically); a parameter with more
// than 1 % of its weight in them gets an infinite variance, the others the pseudo-inverse's. A
// direction that is merely weak (OpenCV's rational numerator and denominator trading off) stays
// in, as in OpenCV's calibrateCamera stdDeviationsIntrinsics (the inverse of J^T J).
Eigen::MatrixXd covariance_inverse(const Eigen::MatrixXd& S) {
  ScaledInverse si = scaled_pseudo_inverse(S, 1e-12);
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (si.null_weight[i] > 1e-4) si.inverse(i, i) = std::numeric_limits<double>::infinity();
  return si.inverse;
}

// Board point P_flat through `pose` and the camera: X = R P + t, q = camera(X). P_flat is
// bowed by `warp` (when given) first; d_q_d_warp (2x2) is then d q / d (kx, ky).
std::optional<cv::Point2d> project_board_point(const Camera& camera, const RotationCache& rotation, const Pose& pose,
                                               const cv::Point3d& P_flat, Mat2X* d_q_d_intrinsics, Mat26* d_q_d_pose,
                                               const cv::Point2d* near, const BoardWarp* warp = nullptr,
                                               Eigen::Matrix2d* d_q_d_warp = nullptr) {
  const cv::Point3d P = warp ? warp->apply(P_flat) : P_flat;
  const cv::Matx33d& Rc = rotation.of(pose.rvec);
  const Eigen::Vector3d RP(Rc(0, 0) * P.x + Rc(0, 1) * P.y + Rc(0, 2) * P.z,
                           Rc(1, 0) * P.x + Rc(1, 1) * P.y + Rc(1, 2) * P.z,
                           Rc(2, 0) * P.x + Rc(2, 1) * P.y + Rc(2, 2) * P.z);
  const Eigen::Vector3d X = RP + Eigen::Vector3d(pose.tvec[0], pose.tvec[1], pose.tvec[2]);
  const bool want_dX = d_q_d_pose || (d_q_d_warp && warp);
  Eigen::Matrix<double, 2, 3> dq_dX;  // d q / d X
  const bool want = d_q_d_intrinsics || want_dX || d_q_d_warp;
  const auto q = camera.project(X, want ? &dq_dX : nullptr, d_q_d_intrinsics, near);
  if (!q) return std::nullopt;
  if (d_q_d_pose) {
    // X(omega, dt) = exp([omega]x) R P + t + dt:  dX/domega = -[R P]x, dX/ddt = I.
    Eigen::Matrix<double, 3, 6> dX;
    dX.block<3, 3>(0, 0) = -skew3(RP);
    dX.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
    *d_q_d_pose = dq_dX * dX;
  }
  if (d_q_d_warp && warp) {
    // dX/dk = R e_z * basis: the board point moves along the board's z axis
    const cv::Vec2d b = warp->basis(P_flat);
    const Eigen::Vector2d dq_dz = dq_dX * Eigen::Vector3d(Rc(0, 2), Rc(1, 2), Rc(2, 2));
    d_q_d_warp->col(0) = b[0] * dq_dz;
    d_q_d_warp->col(1) = b[1] * dq_dz;
  }
  return q;
}

double cost_over(const Board& board, const Observations& obs, const Camera& camera, const std::vector<Pose>& poses,
                 const BoardWarp& warp, bool& projectable) {
  double cost = 0;
  const RotationCache rotation;
  projectable = true;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int j = 0; j < board.size(); ++j) {
      const double w = obs.views[v].weights[j];
      if (!(w > 0)) continue;
      const auto q = project_board_point(camera, rotation, poses[v], board.points[j], nullptr, nullptr,
                                         &obs.views[v].points[j], &warp);
      if (!q) {
        projectable = false;
        return 0;
      }
      const cv::Point2d e = *q - obs.views[v].points[j];
      cost += w * (e.x * e.x + e.y * e.y);
    }
  return cost;
}

}  // namespace

Pose apply_pose_update(const Pose& pose, const Vec6& delta) {
  cv::Matx33d R, dR;
  cv::Rodrigues(pose.rvec, R);
  cv::Rodrigues(cv::Vec3d(delta[0], delta[1], delta[2]), dR);
  Pose out;
  cv::Rodrigues(dR * R, out.rvec);
  out.tvec = pose.tvec + cv::Vec3d(delta[3], delta[4], delta[5]);
  return out;
}

std::optional<cv::Point2d> project_with_jacobians(const cv::Matx33d& K, const DistortionModel* model, const Pose& pose,
                                                  const cv::Point3d& P, Mat2X* d_q_d_intrinsics, Mat26* d_q_d_pose,
                                                  const cv::Point2d* near, const BoardWarp* warp,
                                                  Eigen::Matrix2d* d_q_d_warp) {
  return project_board_point(camera_of(K, model), RotationCache(), pose, P, d_q_d_intrinsics, d_q_d_pose, near, warp,
                             d_q_d_warp);
}

std::optional<double> reprojection_cost(const Board& board, const Observations& obs, const cv::Matx33d& K,
                                        const DistortionModel* model, const std::vector<Pose>& poses,
                                        const BoardWarp& warp) {
  bool projectable = false;
  const double cost = cost_over(board, obs, camera_of(K, model), poses, warp, projectable);
  if (!projectable) return std::nullopt;
  return cost;
}

namespace {

// ---- Set-up: which entries of the intrinsic vector (fx fy cx cy skew k.. c.. kx ky) are
// free, and the map from the solver's vector x_s of them back to (K, model, warp).
struct IntrinsicLayout {
  int np = 0;
  std::vector<int> free;  // indices into the full vector
  int warp_index() const { return 5 + np + 2; }  // kx; ky follows
};

IntrinsicLayout make_layout(const DistortionModel* model, const LmOptions& o) {
  IntrinsicLayout L;
  L.np = num_model_params(model);
  if (o.fix_intrinsics) return L;
  for (int i = 0; i < 5; ++i)
    if (!(i == 4 && o.fix_skew)) L.free.push_back(i);
  for (int k = 0; k < L.np; ++k) {
    bool fixed = false;
    for (int f : o.fixed_params) fixed |= f == k;
    if (!fixed) L.free.push_back(5 + k);
  }
  if (o.refine_centre && model && model->has_centre()) {
    L.free.push_back(5 + L.np);
    L.free.push_back(5 + L.np + 1);
  }
  if (o.board_warp && o.refine_board_warp) {
    L.free.push_back(L.warp_index());
    L.free.push_back(L.warp_index() + 1);
  }
  return L;
}

// The start (K0, p0, centre0, warp0) and x_s -> (K, model, warp): the start with the free
// entries replaced by x_s.
struct IntrinsicStart {
  IntrinsicLayout L;
  cv::Matx33d K0;
  std::vector<double> p0;
  cv::Point2d centre0;
  BoardWarp warp0;

  void apply(const Eigen::VectorXd& xs, cv::Matx33d& K2, DistortionModel* m2, BoardWarp& w2) const {
    const int m = static_cast<int>(L.free.size());
    K2 = K0;
    w2 = warp0;
    std::vector<double> p = p0;
    cv::Point2d c = centre0;
    for (int i = 0; i < m; ++i) {
      const int idx = L.free[i];
      const double v = xs[i];
      if (idx == 0) K2(0, 0) = v;
      else if (idx == 1) K2(1, 1) = v;
      else if (idx == 2) K2(0, 2) = v;
      else if (idx == 3) K2(1, 2) = v;
      else if (idx == 4) K2(0, 1) = v;
      else if (idx < 5 + L.np) p[idx - 5] = v;
      else if (idx == 5 + L.np) c.x = v;
      else if (idx == 5 + L.np + 1) c.y = v;
      else if (idx == L.warp_index()) w2.kx = v;
      else w2.ky = v;
    }
    if (m2) {
      m2->set_params(p);
      m2->set_centre(c);
    }
  }
  Eigen::VectorXd vector() const {
    const int m = static_cast<int>(L.free.size());
    Eigen::VectorXd xs(m);
    for (int i = 0; i < m; ++i) {
      const int idx = L.free[i];
      xs[i] = idx == 0 ? K0(0, 0) : idx == 1 ? K0(1, 1) : idx == 2 ? K0(0, 2) : idx == 3 ? K0(1, 2) : idx == 4 ? K0(0, 1)
            : idx < 5 + L.np ? p0[idx - 5] : idx == 5 + L.np ? centre0.x : idx == 5 + L.np + 1 ? centre0.y
            : idx == L.warp_index() ? warp0.kx : warp0.ky;
    }
    return xs;
  }
};

Pose pose_of(const Vec6& x) { return Pose{cv::Vec3d(x[0], x[1], x[2]), cv::Vec3d(x[3], x[4], x[5])}; }
Vec6 vec_of(const Pose& p) {
  Vec6 x;
  x << p.rvec[0], p.rvec[1], p.rvec[2], p.tvec[0], p.tvec[1], p.tvec[2];
  return x;
}

// ---- Start: J at the start, or NumericalError naming the first corner that cannot be projected.
double start_cost(const Board& board, const Observations& obs, const Camera& camera, const std::vector<Pose>& poses,
                  const BoardWarp& warp) {
  bool projectable = false;
  const double c0 = cost_over(board, obs, camera, poses, warp, projectable);
  if (projectable) return c0;
  std::string where = "a corner";
  const RotationCache rotation;
  const int nv = static_cast<int>(obs.views.size());
  for (int v = 0; v < nv && where == "a corner"; ++v)
    for (int j = 0; j < board.size(); ++j)
      if (obs.views[v].weights[j] > 0 &&
          !project_board_point(camera, rotation, poses[v], board.points[j], nullptr, nullptr, nullptr, &warp)) {
        where = "corner " + std::to_string(j) + " (row " + std::to_string(j / board.width) + ", column " +
                std::to_string(j % board.width) + ") of view '" + obs.views[v].name + "'";
        break;
      }
  throw NumericalError("refinement start: " + where + " is behind the camera or outside the valid domain of model " +
                       (camera.distortion ? camera.distortion->name() : std::string("pin-hole")) +
                       " (rays 90 deg or more off the axis, as a 180 deg fisheye sees, have no pin-hole image)");
}

// ---- Residuals: the block-arrow problem. x_s = the free intrinsic entries, x_b = (rvec, tvec)
// of view b with the local update of apply_pose_update(). `camera` and `warp` follow x_s
// (applied when it changes); trial points are evaluated on copies.
struct Residuals {
  const Board& board;
  const Observations& obs;
  const LmOptions& options;
  const IntrinsicStart& start;
  Camera& camera;      // K and the caller's model, moved to x_s
  BoardWarp& warp;
  Eigen::VectorXd applied;
  const RotationCache rotation;
  Camera trial;        // a copy of the model for the trial points
  std::vector<Pose> trial_poses;

  void apply(const Eigen::VectorXd& x) {
    if (applied == x) return;
    applied = x;
    start.apply(x, camera.K, camera.distortion.get(), warp);
  }

  Problem problem() {
    const IntrinsicLayout& L = start.L;
    const int m = static_cast<int>(L.free.size()), nv = static_cast<int>(obs.views.size());
    Problem prob;
    prob.n_shared = m;
    prob.block_sizes.assign(nv, 6);
    // Each view's Jacobian rows stacked (weighted by sqrt(w)) and multiplied once per view,
    // far cheaper than rank-2 updates of dynamic-size blocks per corner.
    prob.residuals = [this, m](int v, const Eigen::VectorXd& x, const Vec6& xv, Eigen::VectorXd& ev,
                               Eigen::MatrixXd* Jav, Problem::BlockJacobian* Jbv) {
      const IntrinsicLayout& L = start.L;
      apply(x);
      const Pose pose = pose_of(xv);
      const View& view = obs.views[v];
      const int n = view.count_present();
      ev.resize(2 * n);
      if (Jav) Jav->resize(2 * n, m);
      if (Jbv) Jbv->resize(2 * n, 6);
      Mat2X Ja;
      Mat26 Jb;
      Eigen::Matrix2d Jw = Eigen::Matrix2d::Zero();  // d q / d (kx, ky)
      const bool jac = Jav || Jbv;
      int row = 0;
      for (int j = 0; j < board.size(); ++j) {
        const double w = view.weights[j];
        if (!(w > 0)) continue;
        const auto q = project_board_point(camera, rotation, pose, board.points[j], jac ? &Ja : nullptr,
                                           jac ? &Jb : nullptr, &view.points[j], &warp,
                                           jac && options.refine_board_warp ? &Jw : nullptr);
        if (!q) return false;
        const double sw = std::sqrt(w);
        ev[row] = sw * (q->x - view.points[j].x);
        ev[row + 1] = sw * (q->y - view.points[j].y);
        if (Jav)
          for (int c = 0; c < m; ++c) {
            const int idx = L.free[c];
            if (idx >= L.warp_index()) Jav->block<2, 1>(row, c) = sw * Jw.col(idx - L.warp_index());
            else Jav->block<2, 1>(row, c) = sw * Ja.col(idx);
          }
        if (Jbv) Jbv->middleRows<2>(row) = sw * Jb;
        row += 2;
      }
      return true;
    };
    // F at trial points: J of eq. 9 on copies of K, the model and the warp.
    prob.cost = [this, nv](const Eigen::VectorXd& x, const std::vector<Vec6>& xv, double& cost) {
      BoardWarp w2;
      start.apply(x, trial.K, trial.distortion.get(), w2);
      for (int v = 0; v < nv; ++v) trial_poses[v] = pose_of(xv[v]);
      bool projectable = false;
      const double c = cost_over(board, obs, trial, trial_poses, w2, projectable);
      if (projectable) cost = c;
      return projectable;
    };
    prob.block_plus = [](int, const Vec6& x, const Vec6& d, Vec6& out) { out = vec_of(apply_pose_update(pose_of(x), d)); };
    prob.admissible = [this, m](const Eigen::VectorXd& x) {
      const IntrinsicLayout& L = start.L;
      for (int i = 0; i < m; ++i)
        if (L.free[i] >= 5 && L.free[i] < 5 + L.np && !std::isfinite(x[i])) return false;
      cv::Matx33d K2 = start.K0;
      for (int i = 0; i < m; ++i) {
        if (L.free[i] == 0) K2(0, 0) = x[i];
        if (L.free[i] == 1) K2(1, 1) = x[i];
      }
      return K2(0, 0) > 0 && K2(1, 1) > 0;
    };
    // Relative step: against |(fx, fy, cx, cy)|^2 + sum_v (|t_v|^2 + 1).
    prob.scale2 = [this, m, nv](const Eigen::VectorXd& x, const std::vector<Vec6>& xv) {
      double scale2 = 0;
      for (int i = 0; i < m; ++i) {
        const double cur = start.L.free[i] < 4 ? x[i] : 0.0;
        scale2 += cur * cur;
      }
      for (int v = 0; v < nv; ++v) {
        const double t = cv::norm(cv::Vec3d(xv[v][3], xv[v][4], xv[v][5]));
        scale2 += t * t + 1.0;
      }
      return scale2;
    };
    return prob;
  }
};

// ---- Solve: Marquardt damping with a floor, steps accepted when the cost does not rise.
LmSettings solve_settings(const LmOptions& options) {
  LmSettings lm;
  lm.max_iterations = options.max_iterations;
  lm.relative_tolerance = options.cost_tolerance;
  lm.step_tolerance = options.step_tolerance;
  lm.damping = LmSettings::Damping::MarquardtFloor;
  lm.damping_up = 4;
  lm.damping_up_bad = 10;
  lm.max_tries = 40;
  lm.accept_equal = true;
  lm.stop_on_predicted = true;
  return lm;
}

// ---- Finish: covariance of the free intrinsics, sigma^2 S^-1 with the undamped Schur complement.
Eigen::MatrixXd intrinsics_covariance(const Problem& prob, const Eigen::VectorXd& xs, const std::vector<Vec6>& xb,
                                      double final_cost) {
  BlockArrowSystem<6> sys;
  if (!linearise_block_arrow(prob, xs, xb, sys))
    throw NumericalError("refinement: a corner left the valid domain of the model");
  const Eigen::MatrixXd S = schur_complement(sys);
  const int m = static_cast<int>(xs.size()), nv = static_cast<int>(xb.size());
  const int dof = sys.residual_count - m - 6 * nv;
  const double sigma2 = dof > 0 ? final_cost / dof : 0.0;
  return sigma2 * covariance_inverse(S);
}

}  // namespace

LmResult refine_lm(const Board& board, const Observations& obs, cv::Matx33d& K, DistortionModel* model,
                   std::vector<Pose>& poses, const LmOptions& options) {
  const int nv = static_cast<int>(obs.views.size());
  if (static_cast<int>(poses.size()) != nv) throw InputError("refine_lm: one pose per view is needed");
  BoardWarp warp = options.board_warp ? *options.board_warp : BoardWarp{};
  const IntrinsicStart start{make_layout(model, options), K, model ? model->params() : std::vector<double>{},
                             model ? model->centre() : cv::Point2d(), warp};
  Camera camera = camera_of(K, model);
  LmResult res;
  const double c0 = start_cost(board, obs, camera, poses, warp);
  res.initial_cost = c0;

  std::unique_ptr<DistortionModel> trial_model = model ? model->clone() : nullptr;
  Eigen::VectorXd xs = start.vector();
  Residuals r{board, obs, options, start, camera, warp, xs, RotationCache(), camera_of(K, trial_model.get()),
              std::vector<Pose>(nv)};
  const Problem prob = r.problem();
  std::vector<Vec6> xb(nv);
  for (int v = 0; v < nv; ++v) xb[v] = vec_of(poses[v]);

  const LmReport rep = solve_block_arrow(prob, xs, xb, solve_settings(options), &c0);
  if (rep.singular) throw NumericalError("refinement: singular normal equations (a view with too few corners?)");
  if (rep.not_evaluable) throw NumericalError("refinement: a corner left the valid domain of the model");

  r.apply(xs);
  K = camera.K;
  for (int v = 0; v < nv; ++v) poses[v] = pose_of(xb[v]);
  res.iterations = rep.steps;
  res.converged = rep.converged;
  res.final_cost = rep.cost_after;
  if (options.board_warp) *options.board_warp = warp;
  res.free_intrinsics = start.L.free;
  if (xs.size() > 0) res.intrinsics_covariance = intrinsics_covariance(prob, xs, xb, res.final_cost);
  return res;
}

cv::Vec4d intrinsic_sigmas(const LmResult& res) {
  cv::Vec4d s(NAN, NAN, NAN, NAN);
  for (size_t i = 0; i < res.free_intrinsics.size(); ++i) {
    const int idx = res.free_intrinsics[i];
    if (idx < 4 && Eigen::Index(i) < res.intrinsics_covariance.rows()) {
      s[idx] = std::sqrt(res.intrinsics_covariance(Eigen::Index(i), Eigen::Index(i)));
    }
  }
  return s;
}

}  // namespace decal

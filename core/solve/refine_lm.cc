#include "core/solve/refine_lm.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/camera/differentiable.h"
#include "core/error.h"
#include "core/solve/block_arrow_lm.h"
#include "core/solve/scaled_inverse.h"

namespace decal {

namespace {
using Mat2X = IntrinsicsJacobian;
using Mat26 = Eigen::Matrix<double, 2, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d skew3(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return S;
}

const DifferentiableDistortion* differentiable(const DistortionModel* model) {
  if (!model) return nullptr;
  const auto* d = dynamic_cast<const DifferentiableDistortion*>(model);
  if (!d) throw InputError("distortion model " + model->name() + " has no analytic Jacobians (cannot be refined)");
  return d;
}

int num_model_params(const DistortionModel* model) {
  return model ? static_cast<int>(model->params().size()) : 0;
}

// sigma^2-free covariance of the free intrinsics from S: directions with an eigenvalue below 1e-6
// of the largest (scaled) are not determined by the views (e.g. OpenCV's rational numerator and
// denominator trading off); a parameter with more than 1 % of its weight in them gets an
// infinite variance, the others the pseudo-inverse's (their spread with those directions held).
Eigen::MatrixXd covariance_inverse(const Eigen::MatrixXd& S) {
  ScaledInverse si = scaled_pseudo_inverse(S, 1e-6);
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (si.null_weight[i] > 1e-4) si.inverse(i, i) = std::numeric_limits<double>::infinity();
  return si.inverse;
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

namespace {

// What project() needs to know of the model, looked up once per pass over the corners
// rather than per corner (params() copies a vector; the casts are virtual).
struct ProjectionSetup {
  const DistortionModel* model = nullptr;
  const DifferentiableDistortion* diff = nullptr;
  int np = 0;
  bool normalized = false;  // Domain::Normalized (else Pixel)
  bool centre = false;      // has_centre()
  bool rays = false;        // Normalized and sees_past_90(): projected on rays, not X/Z
  // Callers project every corner of a view in turn: the last rotation matrix is kept
  // rather than one cv::Rodrigues per point (it was a quarter of a calibration's time).
  mutable cv::Vec3d cached_rvec{std::numeric_limits<double>::quiet_NaN(), 0, 0};
  mutable cv::Matx33d R;
  explicit ProjectionSetup(const DistortionModel* m)
      : model(m), diff(differentiable(m)), np(num_model_params(m)),
        normalized(m && m->domain() == DistortionModel::Domain::Normalized), centre(m && m->has_centre()),
        rays(normalized && m->sees_past_90()) {}
};

// The Jacobians every projection shares, from dq/d(intrinsics) and dq/dX (X = R P + t).
void finish_projection(const Mat2X& dq_da, const Eigen::Matrix<double, 2, 3>& dq_dX, const Eigen::Vector3d& RP,
                       const cv::Matx33d& Rc, const cv::Point3d& P_flat, Mat2X* d_q_d_intrinsics, Mat26* d_q_d_pose,
                       const BoardWarp* warp, Eigen::Matrix2d* d_q_d_warp) {
  if (d_q_d_intrinsics) *d_q_d_intrinsics = dq_da;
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
}

// P_flat is bowed by `warp` (when given) before it is projected; d_q_d_warp (2x2) is then
// d q / d (kx, ky).
std::optional<cv::Point2d> project(const ProjectionSetup& ps, const cv::Matx33d& K, const Pose& pose,
                                   const cv::Point3d& P_flat, Mat2X* d_q_d_intrinsics, Mat26* d_q_d_pose,
                                   const cv::Point2d* near, const BoardWarp* warp = nullptr,
                                   Eigen::Matrix2d* d_q_d_warp = nullptr) {
  const cv::Point3d P = warp ? warp->apply(P_flat) : P_flat;
  const DistortionModel* model = ps.model;
  const DifferentiableDistortion* diff = ps.diff;
  const int np = ps.np;
  if (!(pose.rvec == ps.cached_rvec)) {
    cv::Rodrigues(pose.rvec, ps.R);
    ps.cached_rvec = pose.rvec;
  }
  const cv::Matx33d& Rc = ps.R;
  const Eigen::Vector3d RP(Rc(0, 0) * P.x + Rc(0, 1) * P.y + Rc(0, 2) * P.z,
                           Rc(1, 0) * P.x + Rc(1, 1) * P.y + Rc(1, 2) * P.z,
                           Rc(2, 0) * P.x + Rc(2, 1) * P.y + Rc(2, 2) * P.z);
  const Eigen::Vector3d X = RP + Eigen::Vector3d(pose.tvec[0], pose.tvec[1], pose.tvec[2]);
  const double fx = K(0, 0), s = K(0, 1), fy = K(1, 1);
  Eigen::Matrix2d Kl;
  Kl << fx, s, 0, fy;
  const bool want = d_q_d_intrinsics || d_q_d_pose || d_q_d_warp;
  Eigen::Matrix2d Din = Eigen::Matrix2d::Identity(), Dc = Eigen::Matrix2d::Zero();
  Matrix2Xd Dk(2, np);
  cv::Point2d q;
  Mat2X dq_da = Mat2X::Zero(2, 5 + np + 2);
  // dq/dX: through x = X/Z for the pin-hole-plane models, directly for models on rays
  Eigen::Matrix<double, 2, 3> dq_dX;
  if (ps.rays) {
    Eigen::Matrix<double, 2, 3> dm_dX = Eigen::Matrix<double, 2, 3>::Zero();
    const auto m = diff->project_ray_with_jacobians(X, want ? &dm_dX : nullptr, want ? &Dk : nullptr);
    if (!m) return std::nullopt;
    q = apply_K(K, *m);
    dq_dX = Kl * dm_dX;
    dq_da.col(0) << m->x, 0;
    dq_da.col(1) << 0, m->y;
    dq_da.col(2) << 1, 0;
    dq_da.col(3) << 0, 1;
    dq_da.col(4) << m->y, 0;
    if (want) dq_da.block(0, 5, 2, np) = Kl * Dk;
    finish_projection(dq_da, dq_dX, RP, Rc, P_flat, d_q_d_intrinsics, d_q_d_pose, warp, d_q_d_warp);
    return q;
  }
  if (!(X[2] > 0)) return std::nullopt;
  const double iz = 1.0 / X[2];
  const cv::Point2d x(X[0] * iz, X[1] * iz);
  Eigen::Matrix<double, 2, 3> dx_dX;
  dx_dX << iz, 0, -X[0] * iz * iz, 0, iz, -X[1] * iz * iz;
  Eigen::Matrix2d dq_dx;
  if (!model) {
    q = apply_K(K, x);
    dq_dx = Kl;
    dq_da.col(0) << x.x, 0;
    dq_da.col(1) << 0, x.y;
    dq_da.col(4) << x.y, 0;
  } else if (ps.normalized) {
    // the detected pixel in normalized coordinates, as the start of an iterative distort
    cv::Point2d xn;
    if (near) {
      const double yn = (near->y - K(1, 2)) / fy;
      xn = {(near->x - K(0, 2) - s * yn) / fx, yn};
    }
    const auto xd = near ? diff->distort_with_jacobians_near(x, xn, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                             want ? &Dc : nullptr)
                         : diff->distort_with_jacobians(x, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                        want ? &Dc : nullptr);
    if (!xd) return std::nullopt;
    q = apply_K(K, *xd);
    dq_dx = Kl * Din;
    dq_da.col(0) << xd->x, 0;
    dq_da.col(1) << 0, xd->y;
    dq_da.col(4) << xd->y, 0;
    if (want) {
      dq_da.block(0, 5, 2, np) = Kl * Dk;
      if (ps.centre) dq_da.block(0, 5 + np, 2, 2) = Kl * Dc;
    }
  } else {
    const cv::Point2d u = apply_K(K, x);
    const auto qd = near ? diff->distort_with_jacobians_near(u, *near, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                             want ? &Dc : nullptr)
                         : diff->distort_with_jacobians(u, want ? &Din : nullptr, want ? &Dk : nullptr,
                                                        want ? &Dc : nullptr);
    if (!qd) return std::nullopt;
    q = *qd;
    dq_dx = Din * Kl;
    Eigen::Matrix<double, 2, 5> du_dK;
    du_dK << x.x, 0, 1, 0, x.y, 0, x.y, 0, 1, 0;
    if (want) {
      dq_da.block(0, 0, 2, 5) = Din * du_dK;
      dq_da.block(0, 5, 2, np) = Dk;
      if (ps.centre) dq_da.block(0, 5 + np, 2, 2) = Dc;
    }
  }
  if (!model || ps.normalized) {
    dq_da.col(2) << 1, 0;
    dq_da.col(3) << 0, 1;
  }
  dq_dX = dq_dx * dx_dX;
  finish_projection(dq_da, dq_dX, RP, Rc, P_flat, d_q_d_intrinsics, d_q_d_pose, warp, d_q_d_warp);
  return q;
}

}  // namespace

std::optional<cv::Point2d> project_with_jacobians(const cv::Matx33d& K, const DistortionModel* model, const Pose& pose,
                                                  const cv::Point3d& P, Mat2X* d_q_d_intrinsics, Mat26* d_q_d_pose,
                                                  const cv::Point2d* near, const BoardWarp* warp,
                                                  Eigen::Matrix2d* d_q_d_warp) {
  return project(ProjectionSetup(model), K, pose, P, d_q_d_intrinsics, d_q_d_pose, near, warp, d_q_d_warp);
}

std::optional<double> reprojection_cost(const Board& board, const Observations& obs, const cv::Matx33d& K,
                                        const DistortionModel* model, const std::vector<Pose>& poses,
                                        const BoardWarp& warp) {
  double cost = 0;
  const ProjectionSetup ps(model);
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int j = 0; j < board.size(); ++j) {
      const double w = obs.views[v].weights[j];
      if (!(w > 0)) continue;
      const auto q = project(ps, K, poses[v], board.points[j], nullptr, nullptr, &obs.views[v].points[j], &warp);
      if (!q) return std::nullopt;
      const cv::Point2d e = *q - obs.views[v].points[j];
      cost += w * (e.x * e.x + e.y * e.y);
    }
  return cost;
}

namespace {

// The intrinsic block: full vector (fx fy cx cy skew k.. c..) and which entries are free.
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

}  // namespace

LmResult refine_lm(const Board& board, const Observations& obs, cv::Matx33d& K, DistortionModel* model,
                   std::vector<Pose>& poses, const LmOptions& options) {
  const int nv = static_cast<int>(obs.views.size());
  if (static_cast<int>(poses.size()) != nv) throw InputError("refine_lm: one pose per view is needed");
  differentiable(model);
  const IntrinsicLayout L = make_layout(model, options);
  const int m = static_cast<int>(L.free.size());
  LmResult res;
  BoardWarp warp = options.board_warp ? *options.board_warp : BoardWarp{};
  const auto c0 = reprojection_cost(board, obs, K, model, poses, warp);
  if (!c0) {
    // name the first corner that cannot be projected
    std::string where = "a corner";
    const ProjectionSetup ps(model);
    for (int v = 0; v < nv && where == "a corner"; ++v)
      for (int j = 0; j < board.size(); ++j)
        if (obs.views[v].weights[j] > 0 && !project(ps, K, poses[v], board.points[j], nullptr, nullptr, nullptr, &warp)) {
          where = "corner " + std::to_string(j) + " (row " + std::to_string(j / board.width) + ", column " +
                  std::to_string(j % board.width) + ") of view '" + obs.views[v].name + "'";
          break;
        }
    throw NumericalError("refinement start: " + where + " is behind the camera or outside the valid domain of model " +
                         (model ? model->name() : std::string("pin-hole")) +
                         " (rays 90 deg or more off the axis, as a 180 deg fisheye sees, have no pin-hole image)");
  }
  res.initial_cost = *c0;

  // The block-arrow problem: x_s = the free intrinsic entries, x_b = (rvec, tvec) of view b
  // with the local update of apply_pose_update(). K, *model and warp follow x_s (applied
  // when it changes); trial points are evaluated on copies.
  using Problem = BlockArrowProblemT<6>;
  auto pose_of = [](const Vec6& x) { return Pose{cv::Vec3d(x[0], x[1], x[2]), cv::Vec3d(x[3], x[4], x[5])}; };
  auto vec_of = [](const Pose& p) {
    Vec6 x;
    x << p.rvec[0], p.rvec[1], p.rvec[2], p.tvec[0], p.tvec[1], p.tvec[2];
    return x;
  };
  const cv::Matx33d K0 = K;
  const std::vector<double> p0 = model ? model->params() : std::vector<double>{};
  const cv::Point2d centre0 = model ? model->centre() : cv::Point2d();
  const BoardWarp warp0 = warp;
  // x_s -> (K, model, warp): the start with the free entries replaced by x_s.
  auto intrinsics_of = [&](const Eigen::VectorXd& xs, cv::Matx33d& K2, DistortionModel* m2, BoardWarp& w2) {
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
  };
  Eigen::VectorXd xs(m);
  for (int i = 0; i < m; ++i) {
    const int idx = L.free[i];
    xs[i] = idx == 0 ? K(0, 0) : idx == 1 ? K(1, 1) : idx == 2 ? K(0, 2) : idx == 3 ? K(1, 2) : idx == 4 ? K(0, 1)
          : idx < 5 + L.np ? p0[idx - 5] : idx == 5 + L.np ? centre0.x : idx == 5 + L.np + 1 ? centre0.y
          : idx == L.warp_index() ? warp.kx : warp.ky;
  }
  std::vector<Vec6> xb(nv);
  for (int v = 0; v < nv; ++v) xb[v] = vec_of(poses[v]);

  Eigen::VectorXd applied = xs;
  auto apply = [&](const Eigen::VectorXd& x) {
    if (applied == x) return;
    applied = x;
    intrinsics_of(x, K, model, warp);
  };
  const ProjectionSetup ps(model);
  Problem prob;
  prob.n_shared = m;
  prob.block_sizes.assign(nv, 6);
  // Each view's Jacobian rows stacked (weighted by sqrt(w)) and multiplied once per view,
  // far cheaper than rank-2 updates of dynamic-size blocks per corner.
  prob.residuals = [&](int v, const Eigen::VectorXd& x, const Vec6& xv, Eigen::VectorXd& ev, Eigen::MatrixXd* Jav,
                       Problem::BlockJacobian* Jbv) {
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
      const auto q = project(ps, K, pose, board.points[j], jac ? &Ja : nullptr, jac ? &Jb : nullptr, &view.points[j],
                             &warp, jac && options.refine_board_warp ? &Jw : nullptr);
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
  std::unique_ptr<DistortionModel> trial = model ? model->clone() : nullptr;
  std::vector<Pose> trial_poses(nv);
  prob.cost = [&](const Eigen::VectorXd& x, const std::vector<Vec6>& xv, double& cost) {
    cv::Matx33d K2;
    BoardWarp w2;
    intrinsics_of(x, K2, trial.get(), w2);
    for (int v = 0; v < nv; ++v) trial_poses[v] = pose_of(xv[v]);
    const auto c = reprojection_cost(board, obs, K2, trial.get(), trial_poses, w2);
    if (c) cost = *c;
    return bool(c);
  };
  prob.block_plus = [&](int, const Vec6& x, const Vec6& d, Vec6& out) { out = vec_of(apply_pose_update(pose_of(x), d)); };
  prob.admissible = [&](const Eigen::VectorXd& x) {
    for (int i = 0; i < m; ++i)
      if (L.free[i] >= 5 && L.free[i] < 5 + L.np && !std::isfinite(x[i])) return false;
    cv::Matx33d K2 = K0;
    for (int i = 0; i < m; ++i) {
      if (L.free[i] == 0) K2(0, 0) = x[i];
      if (L.free[i] == 1) K2(1, 1) = x[i];
    }
    return K2(0, 0) > 0 && K2(1, 1) > 0;
  };
  // Relative step: against |(fx, fy, cx, cy)|^2 + sum_v (|t_v|^2 + 1).
  prob.scale2 = [&](const Eigen::VectorXd& x, const std::vector<Vec6>& xv) {
    double scale2 = 0;
    for (int i = 0; i < m; ++i) {
      const double cur = L.free[i] < 4 ? x[i] : 0.0;
      scale2 += cur * cur;
    }
    for (int v = 0; v < nv; ++v) {
      const double t = cv::norm(cv::Vec3d(xv[v][3], xv[v][4], xv[v][5]));
      scale2 += t * t + 1.0;
    }
    return scale2;
  };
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
  const LmReport rep = solve_block_arrow(prob, xs, xb, lm, &*c0);
  if (rep.singular) throw NumericalError("refinement: singular normal equations (a view with too few corners?)");
  if (rep.not_evaluable) throw NumericalError("refinement: a corner left the valid domain of the model");
  apply(xs);
  for (int v = 0; v < nv; ++v) poses[v] = pose_of(xb[v]);
  res.iterations = rep.steps;
  res.converged = rep.converged;
  res.final_cost = rep.cost_after;
  if (options.board_warp) *options.board_warp = warp;
  // Covariance of the free intrinsics: sigma^2 S^-1 with the undamped Schur complement.
  res.free_intrinsics = L.free;
  if (m > 0) {
    BlockArrowSystem<6> sys;
    if (!linearise_block_arrow(prob, xs, xb, sys))
      throw NumericalError("refinement: a corner left the valid domain of the model");
    const Eigen::MatrixXd S = schur_complement(sys);
    const int dof = sys.residual_count - m - 6 * nv;
    const double sigma2 = dof > 0 ? res.final_cost / dof : 0.0;
    res.intrinsics_covariance = sigma2 * covariance_inverse(S);
  }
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

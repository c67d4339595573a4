#include "core/rig/rig_solve.h"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "core/rig/rig_start.h"
#include "core/solve/refine_lm.h"
#include "core/solve/scaled_inverse.h"

namespace decal {

namespace {
using Vec6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d skew3(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return S;
}

Pose pose_of(const double* x) { return Pose{cv::Vec3d(x[0], x[1], x[2]), cv::Vec3d(x[3], x[4], x[5])}; }
Vec6 vec_of(const Pose& p) {
  Vec6 x;
  x << p.rvec[0], p.rvec[1], p.rvec[2], p.tvec[0], p.tvec[1], p.tvec[2];
  return x;
}
int num_params(const std::shared_ptr<DistortionModel>& m) { return m ? static_cast<int>(m->params().size()) : 0; }

// Entry idx of the intrinsic vector (fx fy cx cy skew k_1..k_N c_x c_y) of refine_lm.h.
double get_entry(const cv::Matx33d& K, const std::vector<double>& p, const cv::Point2d& centre, int idx) {
  const int np = static_cast<int>(p.size());
  switch (idx) {
    case 0: return K(0, 0);
    case 1: return K(1, 1);
    case 2: return K(0, 2);
    case 3: return K(1, 2);
    case 4: return K(0, 1);
    default: return idx < 5 + np ? p[idx - 5] : idx == 5 + np ? centre.x : centre.y;
  }
}
void set_entry(cv::Matx33d& K, std::vector<double>& p, cv::Point2d& centre, int idx, double v) {
  const int np = static_cast<int>(p.size());
  switch (idx) {
    case 0: K(0, 0) = v; break;
    case 1: K(1, 1) = v; break;
    case 2: K(0, 2) = v; break;
    case 3: K(1, 2) = v; break;
    case 4: K(0, 1) = v; break;
    default:
      if (idx < 5 + np) p[idx - 5] = v;
      else if (idx == 5 + np) centre.x = v;
      else centre.y = v;
  }
}
}  // namespace

RigProblem::RigProblem(const Board& board, const RigViews& views, const RigUnknowns& start, int reference,
                       const std::vector<bool>& fix_intrinsics, const std::vector<bool>& free_distortion,
                       const std::vector<bool>& free_centre)
    : board_(board), views_(views), start_(start), reference_(reference) {
  const int nc = static_cast<int>(views.cameras.size());
  const int nf = static_cast<int>(views.frame_ids.size());
  for (auto& m : start_.models)
    if (m) m = std::shared_ptr<DistortionModel>(m->clone());
  work_ = start_;
  for (auto& m : work_.models)
    if (m) m = std::shared_ptr<DistortionModel>(m->clone());
  free_.resize(nc);
  int_offset_.resize(nc);
  ext_offset_.assign(nc, -1);
  for (int c = 0; c < nc; ++c) {
    int_offset_[c] = n_shared_;
    if (!fix_intrinsics.empty() && fix_intrinsics[c]) continue;
    for (int i = 0; i < 4; ++i) free_[c].push_back(i);
    if (free_distortion[c])
      for (int k = 0; k < num_params(start_.models[c]); ++k) free_[c].push_back(5 + k);
    if (c < static_cast<int>(free_centre.size()) && free_centre[c] && start_.models[c] && start_.models[c]->has_centre()) {
      free_[c].push_back(5 + num_params(start_.models[c]));
      free_[c].push_back(6 + num_params(start_.models[c]));
    }
    n_shared_ += static_cast<int>(free_[c].size());
  }
  for (int c = 0; c < nc; ++c)
    if (c != reference) {
      ext_offset_[c] = n_shared_;
      n_shared_ += 6;
    }
  if (start_.refine_warp) {
    warp_offset_ = n_shared_;
    n_shared_ += 2;
  }
  applied_ = shared();

  auto& p = problem_;
  p.n_shared = n_shared_;
  p.block_sizes.assign(nf, 6);
  p.residuals = [this, nc](int f, const Eigen::VectorXd& xs, const Vec6& xb, Eigen::VectorXd& r, Eigen::MatrixXd* Js,
                           BlockArrowProblemT<6>::BlockJacobian* Jb) {
    apply(xs);
    const Pose B = pose_of(xb.data());
    int rows = 0;
    for (int c = 0; c < nc; ++c) {
      const int v = views_.view_at(c, f);
      if (v >= 0) rows += 2 * views_.cameras[c].views[v].count_present();
    }
    r.resize(rows);
    if (Js) Js->setZero(rows, n_shared_);
    if (Jb) Jb->resize(rows, 6);
    const bool jac = Js || Jb;
    int row = 0;
    IntrinsicsJacobian Ja;
    Eigen::Matrix<double, 2, 6> Jp;
    Eigen::Matrix2d Jw;
    const bool warp_jac = Js && warp_offset_ >= 0;
    for (int c = 0; c < nc; ++c) {
      const int v = views_.view_at(c, f);
      if (v < 0) continue;
      const View& view = views_.cameras[c].views[v];
      const Pose& E = work_.cam_from_ref[c];
      const Pose C = c == reference_ ? B : compose(E, B);
      Eigen::Matrix<double, 6, 6> dC_dB = Eigen::Matrix<double, 6, 6>::Identity(), dC_dE = dC_dB;
      if (jac && c != reference_) {
        cv::Matx33d Rc;
        cv::Rodrigues(E.rvec, Rc);
        Eigen::Matrix3d Re;
        cv::cv2eigen(Rc, Re);
        dC_dB.setZero();
        dC_dB.block<3, 3>(0, 0) = Re;
        dC_dB.block<3, 3>(3, 3) = Re;
        const Eigen::Vector3d tb(B.tvec[0], B.tvec[1], B.tvec[2]);
        dC_dE.block<3, 3>(3, 0) = -skew3(Re * tb);
      }
      const DistortionModel* model = work_.models[c].get();
      for (int j = 0; j < board_.size(); ++j) {
        const double w = view.weights[j];
        if (!(w > 0)) continue;
        const auto q = project_with_jacobians(work_.K[c], model, C, board_.points[j], jac ? &Ja : nullptr,
                                              jac ? &Jp : nullptr, &view.points[j], &work_.warp,
                                              warp_jac ? &Jw : nullptr);
        if (!q) return false;
        const double sw = std::sqrt(w);
        r[row] = sw * (q->x - view.points[j].x);
        r[row + 1] = sw * (q->y - view.points[j].y);
        if (Js) {
          for (size_t k = 0; k < free_[c].size(); ++k)
            Js->block<2, 1>(row, int_offset_[c] + static_cast<int>(k)) = sw * Ja.col(free_[c][k]);
          if (c != reference_) Js->block<2, 6>(row, ext_offset_[c]) = sw * Jp * dC_dE;
          if (warp_jac) Js->block<2, 2>(row, warp_offset_) = sw * Jw;
        }
        if (Jb) Jb->middleRows<2>(row) = sw * Jp * dC_dB;
        row += 2;
      }
    }
    return true;
  };
  p.shared_plus = [this, nc](const Eigen::VectorXd& xs, const Eigen::VectorXd& d, Eigen::VectorXd& out) {
    out = xs + d;
    for (int c = 0; c < nc; ++c) {
      const int o = ext_offset_[c];
      if (o < 0) continue;
      const Vec6 step = d.segment<6>(o);
      out.segment<6>(o) = vec_of(apply_pose_update(pose_of(xs.data() + o), step));
    }
  };
  p.block_plus = [](int, const Vec6& x, const Vec6& d, Vec6& out) { out = vec_of(apply_pose_update(pose_of(x.data()), d)); };
  p.admissible = [this, nc](const Eigen::VectorXd& xs) {
    if (!xs.allFinite()) return false;
    for (int c = 0; c < nc; ++c)
      for (size_t k = 0; k < free_[c].size(); ++k)
        if (free_[c][k] < 2 && !(xs[int_offset_[c] + static_cast<int>(k)] > 0)) return false;
    return true;
  };
  p.scale2 = [this, nc](const Eigen::VectorXd& xs, const std::vector<Vec6>& xb) {
    double s = 0;
    for (int c = 0; c < nc; ++c) {
      for (size_t k = 0; k < free_[c].size(); ++k)
        if (free_[c][k] < 4) s += xs[int_offset_[c] + static_cast<int>(k)] * xs[int_offset_[c] + static_cast<int>(k)];
      if (ext_offset_[c] >= 0) s += xs.segment<3>(ext_offset_[c] + 3).squaredNorm() + 1;
    }
    for (const auto& b : xb) s += b.tail<3>().squaredNorm() + 1;
    return s;
  };
}

void RigProblem::apply(const Eigen::VectorXd& xs) const {
  if (applied_.size() == xs.size() && applied_ == xs) return;
  applied_ = xs;
  const int nc = static_cast<int>(views_.cameras.size());
  for (int c = 0; c < nc; ++c) {
    cv::Matx33d K = start_.K[c];
    std::vector<double> p = start_.models[c] ? start_.models[c]->params() : std::vector<double>{};
    cv::Point2d centre = start_.models[c] ? start_.models[c]->centre() : cv::Point2d();
    for (size_t k = 0; k < free_[c].size(); ++k)
      set_entry(K, p, centre, free_[c][k], xs[int_offset_[c] + static_cast<int>(k)]);
    work_.K[c] = K;
    if (work_.models[c]) {
      work_.models[c]->set_params(p);
      work_.models[c]->set_centre(centre);
    }
    work_.cam_from_ref[c] = ext_offset_[c] >= 0 ? pose_of(xs.data() + ext_offset_[c]) : start_.cam_from_ref[c];
  }
  if (warp_offset_ >= 0) {
    work_.warp.kx = xs[warp_offset_];
    work_.warp.ky = xs[warp_offset_ + 1];
  }
}

Eigen::VectorXd RigProblem::shared() const {
  Eigen::VectorXd xs(n_shared_);
  const int nc = static_cast<int>(views_.cameras.size());
  for (int c = 0; c < nc; ++c) {
    const std::vector<double> p = start_.models[c] ? start_.models[c]->params() : std::vector<double>{};
    const cv::Point2d centre = start_.models[c] ? start_.models[c]->centre() : cv::Point2d();
    for (size_t k = 0; k < free_[c].size(); ++k)
      xs[int_offset_[c] + static_cast<int>(k)] = get_entry(start_.K[c], p, centre, free_[c][k]);
    if (ext_offset_[c] >= 0) xs.segment<6>(ext_offset_[c]) = vec_of(start_.cam_from_ref[c]);
  }
  if (warp_offset_ >= 0) xs.segment<2>(warp_offset_) << start_.warp.kx, start_.warp.ky;
  return xs;
}

std::vector<Vec6> RigProblem::blocks() const {
  std::vector<Vec6> xb;
  for (const auto& b : start_.ref_from_board) xb.push_back(vec_of(b));
  return xb;
}

RigUnknowns RigProblem::unpack(const Eigen::VectorXd& xs, const std::vector<Vec6>& xb) const {
  apply(xs);
  RigUnknowns u = work_;
  for (auto& m : u.models)
    if (m) m = std::shared_ptr<DistortionModel>(m->clone());
  u.ref_from_board.clear();
  for (const auto& b : xb) u.ref_from_board.push_back(pose_of(b.data()));
  return u;
}

namespace {

// Residuals q_detected - q_model of every present corner of every camera (all corners of
// `all`, whatever the weights solved on).
std::vector<Residuals> rig_residuals(const Board& board, const RigViews& all, const RigUnknowns& u, int reference) {
  std::vector<Residuals> res(all.cameras.size());
  for (size_t c = 0; c < all.cameras.size(); ++c) {
    const auto& views = all.cameras[c].views;
    res[c].resize(views.size());
    for (size_t v = 0; v < views.size(); ++v) {
      const Pose& B = u.ref_from_board[all.frame_of_view[c][v]];
      const Pose C = static_cast<int>(c) == reference ? B : compose(u.cam_from_ref[c], B);
      res[c][v].resize(board.size());
      for (int j = 0; j < board.size(); ++j) {
        if (!views[v].present(j)) continue;
        const auto q = project_with_jacobians(u.K[c], u.models[c].get(), C, board.points[j], nullptr, nullptr,
                                              &views[v].points[j], &u.warp);
        if (q) res[c][v][j] = views[v].points[j] - *q;
      }
    }
  }
  return res;
}

}  // namespace

RigSolution solve_rig(const Board& board, const RigViews& rv, const RigUnknowns& start,
                      const std::vector<bool>& free_distortion, const RigSolveOptions& options,
                      const std::vector<std::vector<std::vector<double>>>& start_weights) {
  const std::vector<bool>& free_centre = options.free_centre;
  const int nc = static_cast<int>(rv.cameras.size());
  const int nf = static_cast<int>(rv.frame_ids.size());
  RigViews used = rv;
  if (!start_weights.empty())
    for (int c = 0; c < nc; ++c)
      for (size_t v = 0; v < used.cameras[c].views.size(); ++v)
        if (start_weights[c][v].size() == used.cameras[c].views[v].weights.size()) {
          auto& w = used.cameras[c].views[v].weights;
          for (size_t j = 0; j < w.size(); ++j)
            if (!(start_weights[c][v][j] > 0)) w[j] = 0;
        }
  RigSolution sol;
  RigUnknowns current = start;
  // Corners the start cannot project (a model's valid domain ends near them, the start's
  // board pose is another camera's) sit out the first solve; the outlier rounds judge them again.
  {
    const std::vector<Residuals> res0 = rig_residuals(board, used, current, options.reference);
    for (int c = 0; c < nc; ++c)
      for (size_t v = 0; v < used.cameras[c].views.size(); ++v)
        for (int j = 0; j < board.size(); ++j)
          if (used.cameras[c].views[v].present(j) && !res0[c][v][j]) used.cameras[c].views[v].weights[j] = 0;
  }
  std::vector<std::vector<double>> last_weights;
  for (int round = 0;; ++round) {
    RigProblem rp(board, used, current, options.reference, options.fix_intrinsics, free_distortion, free_centre);
    Eigen::VectorXd xs = rp.shared();
    std::vector<Vec6> xb = rp.blocks();
    double c0 = 0;
    if (!block_arrow_cost(rp.problem(), xs, xb, c0, nullptr, nullptr))
      throw NumericalError("rig solve: a corner of the start is behind a camera or outside its model's valid domain");
    LmSettings lm;
    lm.max_iterations = options.max_iterations;
    lm.relative_tolerance = 1e-14;
    lm.step_tolerance = 1e-14;
    lm.damping = LmSettings::Damping::MarquardtFloor;
    lm.damping_up = 4;
    lm.damping_up_bad = 10;
    lm.max_tries = 40;
    lm.accept_equal = true;
    lm.stop_on_predicted = true;
    const LmReport rep = solve_block_arrow(rp.problem(), xs, xb, lm, &c0);
    if (rep.singular) throw NumericalError("rig solve: singular normal equations (a frame with too few corners?)");
    if (rep.not_evaluable) throw NumericalError("rig solve: a corner left a camera model's valid domain");
    current = rp.unpack(xs, xb);
    sol.iterations += rep.steps;

    // Extrinsics' 1-sigma.
    BlockArrowSystem<6> sys;
    sol.extrinsics_sigma.assign(nc, std::nullopt);
    if (linearise_block_arrow(rp.problem(), xs, xb, sys)) {
      const Eigen::MatrixXd S = schur_complement(sys);
      const int dof = sys.residual_count - static_cast<int>(xs.size()) - 6 * nf;
      const double sigma2 = dof > 0 ? rep.cost_after / dof : 0.0;
      const Eigen::MatrixXd cov = sigma2 * scaled_pseudo_inverse(S, 1e-9).inverse;
      for (int c = 0; c < nc; ++c) {
        const int o = rp.extrinsics_offset(c);
        if (o < 0) continue;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov.block<3, 3>(o, o));
        const double rot_deg = std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * 180.0 / M_PI;
        const double trans = std::sqrt(std::max(0.0, cov.block<3, 3>(o + 3, o + 3).trace()));
        sol.extrinsics_sigma[c] = cv::Vec2d(rot_deg, trans);
      }
    }

    if (!options.reject_outliers || round >= options.outliers.max_rounds) break;
    // Judge every corner against the joint solution, all cameras together.
    const std::vector<Residuals> res = rig_residuals(board, rv, current, options.reference);
    Observations all;
    Residuals all_res;
    for (int c = 0; c < nc; ++c) {
      all.views.insert(all.views.end(), rv.cameras[c].views.begin(), rv.cameras[c].views.end());
      all_res.insert(all_res.end(), res[c].begin(), res[c].end());
    }
    const auto thr = robust_threshold(all_res, all, options.outliers);
    if (!thr) break;
    mark_outliers(all, all_res, thr->threshold_px, options.outliers);
    for (size_t v = 0; v < all.views.size(); ++v)
      for (int j = 0; j < board.size(); ++j)
        if (!all_res[v][j]) all.views[v].weights[j] = 0;  // does not project: left out
    std::vector<std::vector<double>> weights;
    for (const auto& v : all.views) weights.push_back(v.weights);
    if (weights == last_weights) break;
    // Same inlier set as solved on: done.
    std::vector<std::vector<double>> solved;
    for (int c = 0; c < nc; ++c)
      for (const auto& v : used.cameras[c].views) solved.push_back(v.weights);
    last_weights = weights;
    if (weights == solved) break;
    size_t k = 0;
    for (int c = 0; c < nc; ++c)
      for (auto& v : used.cameras[c].views) v.weights = weights[k++];
  }

  sol.unknowns = current;
  sol.used = used.cameras;
  sol.outliers.assign(nc, 0);
  sol.camera_rms.assign(nc, 0);
  sol.frame_rms.assign(nf, 0);
  std::vector<double> frame_sse(nf, 0), cam_sse(nc, 0);
  std::vector<int> frame_n(nf, 0), cam_n(nc, 0);
  const std::vector<Residuals> res = rig_residuals(board, used, current, options.reference);
  for (int c = 0; c < nc; ++c)
    for (size_t v = 0; v < used.cameras[c].views.size(); ++v) {
      const View& view = used.cameras[c].views[v];
      const int f = used.frame_of_view[c][v];
      for (int j = 0; j < board.size(); ++j) {
        if (rv.cameras[c].views[v].present(j) && !view.present(j)) ++sol.outliers[c];
        if (!view.present(j) || !res[c][v][j]) continue;
        const double e2 = res[c][v][j]->dot(*res[c][v][j]);
        frame_sse[f] += e2;
        cam_sse[c] += e2;
        ++frame_n[f];
        ++cam_n[c];
      }
    }
  double sse = 0;
  int n = 0;
  for (int c = 0; c < nc; ++c) {
    sol.camera_rms[c] = cam_n[c] ? std::sqrt(cam_sse[c] / cam_n[c]) : 0;
    sse += cam_sse[c];
    n += cam_n[c];
  }
  for (int f = 0; f < nf; ++f) sol.frame_rms[f] = frame_n[f] ? std::sqrt(frame_sse[f] / frame_n[f]) : 0;
  sol.rms = n ? std::sqrt(sse / n) : 0;
  return sol;
}

}  // namespace decal

#include "core/solve/block_arrow_lm.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <nlopt.hpp>

#include "core/error.h"

namespace decal {

namespace {

// Blocks of dynamic size store W_b = J_b^T J_s, fixed-size ones J_s^T J_b (the order of
// the products each family of problems was tuned and verified with).
template <int B>
constexpr bool kBlockMajor = B == Eigen::Dynamic;

template <int B>
void damp_block(const LmSettings& s, double lambda, const typename BlockArrowProblemT<B>::BlockMatrix& V,
                typename BlockArrowProblemT<B>::BlockMatrix& Vd) {
  Vd = V;
  const Eigen::Index n = V.rows();
  switch (s.damping) {
    case LmSettings::Damping::MarquardtFloor:
      for (Eigen::Index i = 0; i < n; ++i) Vd(i, i) += lambda * std::max(V(i, i), 1e-12);
      break;
    case LmSettings::Damping::MarquardtOffset:
      Vd.diagonal() += lambda * (V.diagonal().array() + 1e-12).matrix();
      break;
    case LmSettings::Damping::Levenberg: {
      const double d = lambda * std::max(V.trace() / double(n), 1e-300);
      for (Eigen::Index i = 0; i < n; ++i) Vd(i, i) += d;
      break;
    }
  }
}

// U += J^T J, g += J^T r for a J of R rows, entry by entry (U stays exactly symmetric:
// each product is computed once).
template <int R>
void add_normal_equations(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, Eigen::MatrixXd& U, Eigen::VectorXd& g) {
  const Eigen::Index n = J.cols();
  const double* c = J.data();  // column-major: column i at c + R i
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* cj = c + R * j;
    double* Uj = &U(0, j);
    for (Eigen::Index i = 0; i <= j; ++i) {
      const double* ci = c + R * i;
      double v = ci[0] * cj[0];
      for (int k = 1; k < R; ++k) v += ci[k] * cj[k];
      Uj[i] += v;
      if (i != j) U(j, i) += v;
    }
    double v = cj[0] * r[0];
    for (int k = 1; k < R; ++k) v += cj[k] * r[k];
    g[j] += v;
  }
}

template <int B>
BlockArrowObserver<B>& observer() {
  static BlockArrowObserver<B> o;
  return o;
}

template <int B>
bool evaluate_cost(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                   const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, double& cost) {
  if (p.cost) return p.cost(xs, xb, cost) && std::isfinite(cost);
  return block_arrow_cost<B>(p, xs, xb, cost, nullptr, nullptr);
}

}  // namespace

template <int B>
bool block_arrow_cost(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                      const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, double& cost,
                      Eigen::VectorXd* g_s, std::vector<typename BlockArrowProblemT<B>::BlockVector>* g_b,
                      int* residual_count) {
  cost = 0.0;
  if (g_s) *g_s = Eigen::VectorXd::Zero(p.n_shared);
  if (g_b) g_b->resize(xb.size());
  int count = 0;
  Eigen::VectorXd r;
  Eigen::MatrixXd Js;
  typename BlockArrowProblemT<B>::BlockJacobian Jb;
  const bool grad = g_s || g_b;
  for (size_t b = 0; b < xb.size(); ++b) {
    if (!p.residuals(int(b), xs, xb[b], r, grad ? &Js : nullptr, grad ? &Jb : nullptr)) return false;
    cost += r.squaredNorm();
    count += int(r.size());
    if (g_s) *g_s += 2.0 * Js.transpose() * r;
    if (g_b) (*g_b)[b] = 2.0 * Jb.transpose() * r;
  }
  if (residual_count) *residual_count = count;
  return std::isfinite(cost);
}

template <int B>
bool linearise_block_arrow(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                           const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, BlockArrowSystem<B>& sys) {
  const int ns = p.n_shared;
  const size_t nb = xb.size();
  sys.U.setZero(ns, ns);
  sys.g.setZero(ns);
  sys.V.resize(nb);
  sys.gb.resize(nb);
  sys.W.resize(nb);
  sys.residual_count = 0;
  Eigen::VectorXd r;
  Eigen::MatrixXd Js;
  typename BlockArrowProblemT<B>::BlockJacobian Jb;
  for (size_t b = 0; b < nb; ++b) {
    if (!p.residuals(int(b), xs, xb[b], r, &Js, &Jb)) return false;
    // One sample's residuals (1 or 2 rows): products of known depth, not a GEMM call,
    // which would cost far more than the product.
    if (r.size() == 2) {
      add_normal_equations<2>(Js, r, sys.U, sys.g);
    } else if (r.size() == 1) {
      add_normal_equations<1>(Js, r, sys.U, sys.g);
    } else {
      sys.U.noalias() += Js.transpose() * Js;
      sys.g.noalias() += Js.transpose() * r;
    }
    sys.residual_count += int(r.size());
    if (p.block_sizes[b] == 0) continue;  // a group of residuals of the shared unknowns only
    sys.V[b].noalias() = Jb.transpose() * Jb;
    sys.gb[b].noalias() = Jb.transpose() * r;
    if constexpr (kBlockMajor<B>) sys.W[b].noalias() = Jb.transpose() * Js;
    else sys.W[b].noalias() = Js.transpose() * Jb;
  }
  return true;
}

template <int B>
Eigen::MatrixXd schur_complement(const BlockArrowSystem<B>& sys) {
  Eigen::MatrixXd S = sys.U;
  for (size_t b = 0; b < sys.V.size(); ++b) {
    if (sys.V[b].size() == 0) continue;
    Eigen::LDLT<typename BlockArrowProblemT<B>::BlockMatrix> Vl(sys.V[b]);
    if constexpr (kBlockMajor<B>) S.noalias() -= sys.W[b].transpose() * Vl.solve(sys.W[b]);
    else S.noalias() -= sys.W[b] * Vl.solve(sys.W[b].transpose());
  }
  return S;
}

template <int B>
LmReport solve_block_arrow(const BlockArrowProblemT<B>& p, Eigen::VectorXd& xs,
                           std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, const LmSettings& settings,
                           const double* start_cost) {
  using BlockVector = typename BlockArrowProblemT<B>::BlockVector;
  using BlockMatrix = typename BlockArrowProblemT<B>::BlockMatrix;
  const int ns = p.n_shared;
  const size_t nb = xb.size();
  if (observer<B>()) observer<B>()(p, xs, xb);
  LmReport rep;
  double cost;
  if (start_cost) {
    cost = *start_cost;
  } else if (!evaluate_cost<B>(p, xs, xb, cost)) {
    throw NumericalError("least squares: the starting point is outside the model's valid region");
  }
  rep.cost_before = cost;
  double lambda = settings.initial_damping;
  const bool want_step = settings.step_tolerance > 0;

  BlockArrowSystem<B> sys;
  std::vector<Eigen::LDLT<BlockMatrix>> Vinv(nb);
  std::vector<BlockVector> db(nb), xb_new(nb);
  BlockMatrix Vd;
  Eigen::VectorXd xs_new;
  if (cost == 0) rep.converged = true;  // the minimum
  for (int it = 0; it < settings.max_iterations && !rep.converged; ++it) {
    if (!linearise_block_arrow<B>(p, xs, xb, sys)) {
      rep.not_evaluable = true;
      break;
    }
    rep.iterations = it + 1;
    rep.residual_count = sys.residual_count;
    bool accepted = false;
    for (int tries = 0; tries < settings.max_tries && !accepted && lambda < settings.max_damping; ++tries) {
      // Damped Schur complement on the shared unknowns.
      Eigen::MatrixXd S = sys.U;
      Eigen::VectorXd rhs = -sys.g;
      if (settings.damping == LmSettings::Damping::MarquardtFloor)
        for (int i = 0; i < ns; ++i) S(i, i) += lambda * std::max(sys.U(i, i), 1e-12);
      else if (settings.damping == LmSettings::Damping::Levenberg && ns > 0) {
        const double d = lambda * std::max(sys.U.trace() / double(ns), 1e-300);
        for (int i = 0; i < ns; ++i) S(i, i) += d;
      }
      for (size_t b = 0; b < nb; ++b) {
        if (p.block_sizes[b] == 0) continue;
        damp_block<B>(settings, lambda, sys.V[b], Vd);
        Vinv[b].compute(Vd);
        if (Vinv[b].info() != Eigen::Success) rep.singular = true;
        if (ns == 0) continue;
        if constexpr (kBlockMajor<B>) {
          const Eigen::MatrixXd UiW = Vinv[b].solve(sys.W[b]);
          S.noalias() -= sys.W[b].transpose() * UiW;
          rhs.noalias() += sys.W[b].transpose() * Vinv[b].solve(sys.gb[b]);
        } else {
          const Eigen::MatrixXd VinvWt = Vinv[b].solve(sys.W[b].transpose());
          S.noalias() -= sys.W[b] * VinvWt;
          rhs.noalias() += sys.W[b] * Vinv[b].solve(sys.gb[b]);
        }
      }
      if (rep.singular) break;
      if (settings.damping == LmSettings::Damping::MarquardtOffset)
        S.diagonal() += lambda * (sys.U.diagonal().array() + 1e-12).matrix();
      Eigen::VectorXd ds = Eigen::VectorXd::Zero(ns);
      if (ns > 0) {
        Eigen::LDLT<Eigen::MatrixXd> Sl(S);
        ds = Sl.solve(rhs);
        if (Sl.info() != Eigen::Success || !ds.allFinite()) {
          lambda *= settings.damping_up_bad;
          continue;
        }
      }
      if (p.shared_plus) p.shared_plus(xs, ds, xs_new);
      else xs_new = xs + ds;
      if (p.admissible && !p.admissible(xs_new)) {
        lambda *= settings.damping_up_bad;
        continue;
      }
      // Back-substitution for the blocks; the step's size and predicted decrease.
      double step2 = want_step ? ds.squaredNorm() : 0.0;
      double predicted = settings.stop_on_predicted && ns > 0 ? -2.0 * sys.g.dot(ds) - ds.dot(sys.U * ds) : 0.0;
      for (size_t b = 0; b < nb; ++b) {
        if (p.block_sizes[b] == 0) {
          if (xb_new[b].size() != 0 || xb[b].size() != 0) xb_new[b] = xb[b];
          continue;
        }
        if constexpr (kBlockMajor<B>) {
          db[b] = Vinv[b].solve(-sys.gb[b] - sys.W[b] * ds);
        } else {
          db[b] = Vinv[b].solve(-sys.gb[b] - (ns > 0 ? BlockVector(sys.W[b].transpose() * ds) : BlockVector::Zero()));
        }
        if (p.block_plus) p.block_plus(int(b), xb[b], db[b], xb_new[b]);
        else xb_new[b] = xb[b] + db[b];
        if (want_step) step2 += db[b].squaredNorm();
        if (settings.stop_on_predicted) {
          double cross = 0.0;
          if (ns > 0) {
            if constexpr (kBlockMajor<B>) cross = 2.0 * db[b].dot(sys.W[b] * ds);
            else cross = 2.0 * ds.dot(sys.W[b] * db[b]);
          }
          predicted -= 2.0 * sys.gb[b].dot(db[b]) + db[b].dot(sys.V[b] * db[b]) + cross;
        }
      }
      // Nothing left to gain (at the minimum to rounding): stop instead of trying ever
      // larger damping, cost evaluations that cannot succeed.
      if (settings.stop_on_predicted && predicted <= settings.relative_tolerance * cost) break;
      double cost_new;
      if (evaluate_cost<B>(p, xs_new, xb_new, cost_new) &&
          (settings.accept_equal ? cost_new <= cost : cost_new < cost)) {
        const double decrease = cost - cost_new;
        const double scale2 = want_step ? (p.scale2 ? p.scale2(xs, xb) : 1.0) : 1.0;
        xs.swap(xs_new);
        xb.swap(xb_new);
        accepted = true;
        ++rep.steps;
        lambda = std::max(lambda / settings.damping_down, settings.min_damping);
        const bool small = decrease <= settings.relative_tolerance * cost ||
                           (want_step && std::sqrt(step2 / std::max(scale2, 1e-300)) <= settings.step_tolerance) ||
                           cost_new == 0;
        cost = cost_new;
        if (small) rep.converged = true;
      } else {
        lambda *= settings.damping_up;
      }
    }
    if (rep.singular) break;
    if (!accepted) rep.converged = true;  // no step lowers F: converged to rounding
  }
  rep.cost_after = cost;
  return rep;
}

template <int B>
double block_arrow_jacobian_error(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                                  const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb) {
  using BlockVector = typename BlockArrowProblemT<B>::BlockVector;
  double worst = 0;
  Eigen::VectorXd r, rp, rm, xs_p, xs_m;
  Eigen::MatrixXd Js;
  typename BlockArrowProblemT<B>::BlockJacobian Jb;
  // Column `J` against (r(+h) - r(-h)) / 2h, h = 1e-6 (1 + |x_k|) (x_k = 0 on a manifold) but
  // at most what moves the residuals by ~1e-5 (parameters of very different scales); a
  // column whose step moves the residuals by less than 1e-8 is left out (roundoff would
  // dominate the difference).
  auto compare = [&](const Eigen::VectorXd& J, double xk, const std::function<bool(double, Eigen::VectorXd&)>& at) {
    const double jmax = J.cwiseAbs().maxCoeff();
    const double h = std::min(1e-6 * (1 + std::abs(xk)), jmax > 0 ? 1e-5 / jmax : 1.0);
    if (jmax * h < 1e-8) return;
    if (!at(h, rp) || !at(-h, rm)) return;
    const Eigen::VectorXd fd = (rp - rm) / (2 * h);
    worst = std::max(worst, (fd - J).cwiseAbs().maxCoeff() / std::max(jmax, 1e-12));
  };
  for (size_t b = 0; b < xb.size(); ++b) {
    if (!p.residuals(int(b), xs, xb[b], r, &Js, &Jb) || r.size() == 0) continue;
    for (int k = 0; k < p.n_shared; ++k)
      compare(Js.col(k), p.shared_plus ? 0.0 : xs[k], [&](double h, Eigen::VectorXd& out) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(p.n_shared), x;
        d[k] = h;
        if (p.shared_plus) p.shared_plus(xs, d, x);
        else x = xs + d;
        return p.residuals(int(b), x, xb[b], out, nullptr, nullptr);
      });
    for (int k = 0; k < p.block_sizes[b]; ++k)
      compare(Jb.col(k), p.block_plus ? 0.0 : xb[b][k], [&](double h, Eigen::VectorXd& out) {
        BlockVector d = BlockVector::Zero(p.block_sizes[b]), x;
        d[k] = h;
        if (p.block_plus) p.block_plus(int(b), xb[b], d, x);
        else x = xb[b] + d;
        return p.residuals(int(b), xs, x, out, nullptr, nullptr);
      });
  }
  if (!xb.empty()) p.residuals(0, xs, xb[0], r, nullptr, nullptr);  // callers' caches back at xs
  return worst;
}

template <int B>
void set_block_arrow_observer(BlockArrowObserver<B> o) {
  observer<B>() = std::move(o);
}

int polish_block_arrow_nlopt(const BlockArrowProblem& p, Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb,
                             int max_evaluations, const ExtraTerm& extra) {
  const int ns = p.n_shared;
  int n = ns;
  for (int s : p.block_sizes) n += s;
  auto unpack = [&](const double* x, Eigen::VectorXd& s, std::vector<Eigen::VectorXd>& b) {
    s = Eigen::Map<const Eigen::VectorXd>(x, ns);
    b.resize(xb.size());
    int o = ns;
    for (size_t k = 0; k < xb.size(); ++k) {
      b[k] = Eigen::Map<const Eigen::VectorXd>(x + o, p.block_sizes[k]);
      o += p.block_sizes[k];
    }
  };
  std::vector<double> x(n);
  {
    int o = 0;
    for (int i = 0; i < ns; ++i) x[o++] = xs[i];
    for (const auto& b : xb)
      for (int i = 0; i < b.size(); ++i) x[o++] = b[i];
  }
  struct State {
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> best_x;
    int evaluations = 0;
  } st;
  auto objective = [&](const std::vector<double>& xv, std::vector<double>& grad) -> double {
    ++st.evaluations;
    Eigen::VectorXd s, gs;
    std::vector<Eigen::VectorXd> b, gb;
    unpack(xv.data(), s, b);
    double f;
    const bool need = !grad.empty();
    if (!block_arrow_cost<Eigen::Dynamic>(p, s, b, f, need ? &gs : nullptr, need ? &gb : nullptr)) {
      if (need) std::fill(grad.begin(), grad.end(), 0.0);
      return HUGE_VAL;
    }
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    if (need) {
      g.head(ns) = gs;
      int o = ns;
      for (size_t k = 0; k < gb.size(); ++k) {
        g.segment(o, gb[k].size()) = gb[k];
        o += int(gb[k].size());
      }
    }
    if (extra) f += extra(Eigen::Map<const Eigen::VectorXd>(xv.data(), n), g);
    if (need) Eigen::Map<Eigen::VectorXd>(grad.data(), n) = g;
    if (f < st.best) {
      st.best = f;
      st.best_x = xv;
    }
    return f;
  };
  using Obj = decltype(objective);
  nlopt::opt opt(nlopt::LD_LBFGS, unsigned(n));
  opt.set_min_objective(
      [](const std::vector<double>& xv, std::vector<double>& grad, void* data) -> double {
        return (*static_cast<Obj*>(data))(xv, grad);
      },
      &objective);
  opt.set_maxeval(max_evaluations);
  opt.set_ftol_rel(1e-15);
  opt.set_xtol_rel(1e-14);
  double fopt = 0;
  double f0;
  {
    std::vector<double> g0;
    f0 = objective(x, g0);
  }
  try {
    opt.optimize(x, fopt);
  } catch (const nlopt::roundoff_limited&) {
  } catch (const nlopt::forced_stop&) {
  } catch (const std::runtime_error&) {
    // "nlopt failure": LBFGS found no descent from an (LM-)converged point; keep the best x.
  }
  if (st.best < f0 && !st.best_x.empty()) {
    Eigen::VectorXd s;
    std::vector<Eigen::VectorXd> b;
    unpack(st.best_x.data(), s, b);
    xs = s;
    xb = b;
  }
  return st.evaluations;
}

#define DECAL_BLOCK_ARROW_INSTANCES(B)                                                                              \
  template bool block_arrow_cost<B>(const BlockArrowProblemT<B>&, const Eigen::VectorXd&,                         \
                                    const std::vector<BlockArrowProblemT<B>::BlockVector>&, double&,              \
                                    Eigen::VectorXd*, std::vector<BlockArrowProblemT<B>::BlockVector>*, int*);    \
  template bool linearise_block_arrow<B>(const BlockArrowProblemT<B>&, const Eigen::VectorXd&,                    \
                                         const std::vector<BlockArrowProblemT<B>::BlockVector>&,                  \
                                         BlockArrowSystem<B>&);                                                   \
  template Eigen::MatrixXd schur_complement<B>(const BlockArrowSystem<B>&);                                       \
  template LmReport solve_block_arrow<B>(const BlockArrowProblemT<B>&, Eigen::VectorXd&,                          \
                                         std::vector<BlockArrowProblemT<B>::BlockVector>&, const LmSettings&,     \
                                         const double*);                                                  \
  template double block_arrow_jacobian_error<B>(const BlockArrowProblemT<B>&, const Eigen::VectorXd&,             \
                                                const std::vector<BlockArrowProblemT<B>::BlockVector>&);          \
  template void set_block_arrow_observer<B>(BlockArrowObserver<B>);
DECAL_BLOCK_ARROW_INSTANCES(Eigen::Dynamic)
DECAL_BLOCK_ARROW_INSTANCES(6)
#undef DECAL_BLOCK_ARROW_INSTANCES

}  // namespace decal

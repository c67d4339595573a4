#include "core/solve/decoupled_lm.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <nlopt.hpp>

#include "core/error.h"

namespace decal {

bool block_arrow_cost(const BlockArrowProblem& p, const Eigen::VectorXd& xs, const std::vector<Eigen::VectorXd>& xb,
                      double& cost, Eigen::VectorXd* g_s, std::vector<Eigen::VectorXd>* g_b, int* residual_count) {
  cost = 0.0;
  if (g_s) *g_s = Eigen::VectorXd::Zero(p.n_shared);
  if (g_b) g_b->resize(xb.size());
  int count = 0;
  Eigen::VectorXd r;
  Eigen::MatrixXd Js, Jb;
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

LmReport solve_block_arrow(const BlockArrowProblem& p, Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb,
                           const LmSettings& settings) {
  const int ns = p.n_shared;
  const size_t nb = xb.size();
  LmReport rep;
  double cost;
  if (!block_arrow_cost(p, xs, xb, cost, nullptr, nullptr, &rep.residual_count))
    throw NumericalError("least squares: the starting point is outside the model's valid region");
  rep.cost_before = cost;
  double mu = settings.initial_damping;

  Eigen::MatrixXd Ass(ns, ns);
  Eigen::VectorXd gs(ns);
  std::vector<Eigen::MatrixXd> U(nb), W(nb);
  std::vector<Eigen::VectorXd> gb(nb);
  Eigen::VectorXd r;
  Eigen::MatrixXd Js, Jb;

  for (int it = 0; it < settings.max_iterations; ++it) {
    // Linearise.
    Ass.setZero();
    gs.setZero();
    for (size_t b = 0; b < nb; ++b) {
      p.residuals(int(b), xs, xb[b], r, &Js, &Jb);
      Ass.noalias() += Js.transpose() * Js;
      gs.noalias() += Js.transpose() * r;
      U[b] = Jb.transpose() * Jb;
      W[b] = Jb.transpose() * Js;
      gb[b] = Jb.transpose() * r;
    }
    rep.iterations = it + 1;
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      // Damped Schur complement.
      Eigen::MatrixXd S = Ass;
      Eigen::VectorXd rhs = -gs;
      std::vector<Eigen::LDLT<Eigen::MatrixXd>> Uinv(nb);
      for (size_t b = 0; b < nb; ++b) {
        Eigen::MatrixXd Ud = U[b];
        Ud.diagonal() += mu * (U[b].diagonal().array() + 1e-12).matrix();
        Uinv[b].compute(Ud);
        const Eigen::MatrixXd UiW = Uinv[b].solve(W[b]);
        S.noalias() -= W[b].transpose() * UiW;
        rhs.noalias() += W[b].transpose() * Uinv[b].solve(gb[b]);
      }
      S.diagonal() += mu * (Ass.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd ds = ns > 0 ? Eigen::VectorXd(S.ldlt().solve(rhs)) : Eigen::VectorXd();
      Eigen::VectorXd xs_new = xs + ds;
      std::vector<Eigen::VectorXd> xb_new(nb);
      for (size_t b = 0; b < nb; ++b) xb_new[b] = xb[b] + Uinv[b].solve(-gb[b] - W[b] * ds);
      double cost_new;
      if (xs_new.allFinite() && block_arrow_cost(p, xs_new, xb_new, cost_new, nullptr, nullptr) && cost_new < cost) {
        const double decrease = (cost - cost_new) / std::max(cost, 1e-300);
        xs = xs_new;
        xb = xb_new;
        cost = cost_new;
        mu = std::max(mu / 3.0, 1e-12);
        accepted = true;
        if (decrease < settings.relative_tolerance) {
          rep.cost_after = cost;
          return rep;
        }
      } else {
        mu *= 6.0;
      }
    }
    if (!accepted) break;  // no step lowers F: converged to rounding
  }
  rep.cost_after = cost;
  return rep;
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
    if (!block_arrow_cost(p, s, b, f, need ? &gs : nullptr, need ? &gb : nullptr)) {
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

}  // namespace decal

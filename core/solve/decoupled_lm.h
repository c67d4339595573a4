// Levenberg-Marquardt for "block-arrow" least squares, the structure shared by the
// decoupled method's problems: a few shared unknowns x_s (distortion, centre, intrinsics)
// and one block x_b per view (a homography or a pose) whose residuals depend only on x_s
// and x_b. The normal equations are solved by the Schur complement on the view blocks,
// so one iteration costs O(views) instead of O(views^3).
//
// Minimises  F = sum_b |r_b(x_s, x_b)|^2  with Marquardt's scaled damping
// (J^T J + mu diag(J^T J)) dx = -J^T r. A block whose residuals cannot be evaluated
// (returns false: e.g. a point left the model's valid region) rejects the step.
// Then, optionally, an NLopt LD_LBFGS polish of F (+ an extra smooth term) with the
// analytic gradient 2 J^T r (+ the term's gradient).
#pragma once
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace decal {

struct BlockArrowProblem {
  int n_shared = 0;
  std::vector<int> block_sizes;
  // Residuals of block b and, when the pointers are non-null, their Jacobians w.r.t. x_s
  // (rows x n_shared) and x_b (rows x block_sizes[b]). False = not evaluable here.
  std::function<bool(int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& xb, Eigen::VectorXd& r,
                     Eigen::MatrixXd* J_s, Eigen::MatrixXd* J_b)>
      residuals;
};

struct LmSettings {
  int max_iterations = 100;
  double relative_tolerance = 1e-10;  // stop when an accepted step lowers F by less
  double initial_damping = 1e-3;
};

struct LmReport {
  double cost_before = 0, cost_after = 0;  // F
  int iterations = 0;
  int residual_count = 0;
};

// Cost and (optionally) gradient 2 J^T r, split as the unknowns. nullopt-like false when a
// block is not evaluable.
bool block_arrow_cost(const BlockArrowProblem& p, const Eigen::VectorXd& xs, const std::vector<Eigen::VectorXd>& xb,
                      double& cost, Eigen::VectorXd* g_s, std::vector<Eigen::VectorXd>* g_b, int* residual_count = nullptr);

// Throws NumericalError when the start is not evaluable.
LmReport solve_block_arrow(const BlockArrowProblem& p, Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb,
                           const LmSettings& settings = {});

// Extra smooth term over the flattened unknowns [x_s, x_0, x_1, ...]: returns its value
// and adds its gradient to `grad`.
using ExtraTerm = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

// NLopt LD_LBFGS polish of F (+ extra). Keeps x on roundoff_limited / forced_stop.
// Returns the number of evaluations; the result is kept only if it lowers the objective.
int polish_block_arrow_nlopt(const BlockArrowProblem& p, Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb,
                             int max_evaluations, const ExtraTerm& extra = nullptr);

}  // namespace decal

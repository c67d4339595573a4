// Levenberg-Marquardt for "block-arrow" least squares, the one solver of every least-squares
// fit in decal: a few shared unknowns x_s (intrinsics, distortion, centre) and one block x_b
// per view (a pose or a homography) whose residuals depend only on x_s and x_b:
//
//   F = sum_b |r_b(x_s, x_b)|^2      (or a caller's cost, e.g. robust, evaluated at trial points)
//
// The caller supplies each block's residuals and analytic Jacobians. The normal equations
//   [U   W ] [dx_s]   [-g_s]      U = sum J_s^T J_s,  V_b = J_b^T J_b,  W_b = J_s^T J_b
//   [W^T V ] [dx_b] = [-g_b]
// are solved by the Schur complement on the blocks, S = U - sum_b W_b V_b^-1 W_b^T, so one
// iteration costs O(blocks) instead of O(blocks^3). A dense problem is the case of blocks
// of size 0 (they only group residuals, e.g. one per sample or per chunk of points).
//
// x_s and x_b may be stored on a manifold (a rotation, a pose): the Jacobians are then with
// respect to a local update of n_shared / block_sizes[b] entries, applied by shared_plus /
// block_plus (default: addition, and storage size = update size).
//
// A step is accepted when F falls (or stays, with accept_equal); damping falls by
// damping_down on success and rises by damping_up on failure (damping_up_bad when the step
// is not even computable or not admissible). Stops when an accepted step lowers F by at most
// relative_tolerance * F, moves x by at most step_tolerance (relative to the caller's
// scale2, absolute without), when no step within max_tries lowers F, or after
// max_iterations linearisations.
#pragma once
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace decal {

// B: the size of every block when known at compile time (poses: 6), else Eigen::Dynamic.
template <int B>
struct BlockArrowProblemT {
  using BlockVector = Eigen::Matrix<double, B, 1>;
  using BlockMatrix = Eigen::Matrix<double, B, B>;
  using BlockJacobian = Eigen::Matrix<double, Eigen::Dynamic, B>;

  int n_shared = 0;              // size of the update of x_s (columns of J_s)
  std::vector<int> block_sizes;  // size of the update of each x_b (columns of J_b)
  // Residuals of block b and, when the pointers are non-null, their Jacobians w.r.t. the
  // update of x_s (rows x n_shared) and of x_b (rows x block_sizes[b]). False = not
  // evaluable here (e.g. a point left the model's valid region): the step is refused.
  std::function<bool(int b, const Eigen::VectorXd& xs, const BlockVector& xb, Eigen::VectorXd& r,
                     Eigen::MatrixXd* J_s, BlockJacobian* J_b)>
      residuals;

  // Optional. F at (xs, xb) when it is not sum |r_b|^2 (a robust cost whose residuals are
  // the reweighted ones, or a caller's own summation); false = not evaluable.
  std::function<bool(const Eigen::VectorXd& xs, const std::vector<BlockVector>& xb, double& cost)> cost;
  // Optional. x_s (+) dx_s and x_b (+) dx_b (default: addition).
  std::function<void(const Eigen::VectorXd& xs, const Eigen::VectorXd& dxs, Eigen::VectorXd& out)> shared_plus;
  std::function<void(int b, const BlockVector& xb, const BlockVector& dxb, BlockVector& out)> block_plus;
  // Optional. False refuses a step to these shared unknowns without evaluating F.
  std::function<bool(const Eigen::VectorXd& xs)> admissible;
  // Optional. The squared size of x for the relative step test (default 1: absolute).
  std::function<double(const Eigen::VectorXd& xs, const std::vector<BlockVector>& xb)> scale2;
};
using BlockArrowProblem = BlockArrowProblemT<Eigen::Dynamic>;

struct LmSettings {
  int max_iterations = 100;           // linearisations
  double relative_tolerance = 1e-10;  // stop when an accepted step lowers F by at most this fraction
  double step_tolerance = 0;          // ... or moves x by at most this (0: no step test)
  double initial_damping = 1e-3;
  // How lambda enters the normal equations' diagonal d:
  //   MarquardtFloor   d + lambda max(d, 1e-12), on the shared block before the Schur complement
  //   MarquardtOffset  d + lambda (d + 1e-12), on the shared block after it
  //   Levenberg        d + lambda mean(d): the same for every entry of a block
  // (the two Marquardt forms are the same method; each keeps its callers' results bit for bit)
  enum class Damping { MarquardtFloor, MarquardtOffset, Levenberg } damping = Damping::MarquardtOffset;
  double damping_down = 3, damping_up = 6, damping_up_bad = 6;
  double min_damping = 1e-12, max_damping = std::numeric_limits<double>::infinity();
  int max_tries = 12;                 // damping increases per linearisation
  bool accept_equal = false;          // accept a step that leaves F equal
  // Stop (converged) when the decrease the linear model predicts is at most
  // relative_tolerance * F: no cost evaluation that cannot succeed.
  bool stop_on_predicted = false;
};

struct LmReport {
  double cost_before = 0, cost_after = 0;  // F
  int iterations = 0;                      // linearisations
  int steps = 0;                           // accepted steps
  int residual_count = 0;
  bool converged = false;   // a tolerance was met or no step lowers F (not the iteration cap)
  bool singular = false;    // a block's damped normal matrix could not be factored: stopped
  bool not_evaluable = false;  // the residuals failed at an accepted point: stopped
};

// The undamped normal equations at (xs, xb). W_b is stored as J_b^T J_s (block x shared)
// for blocks of dynamic size and as J_s^T J_b (shared x block) for fixed-size blocks.
template <int B>
struct BlockArrowSystem {
  Eigen::MatrixXd U;  // J_s^T J_s
  Eigen::VectorXd g;  // J_s^T r
  std::vector<typename BlockArrowProblemT<B>::BlockMatrix> V;
  std::vector<typename BlockArrowProblemT<B>::BlockVector> gb;
  std::vector<Eigen::MatrixXd> W;
  int residual_count = 0;
};

// Cost sum |r_b|^2 and (optionally) the gradient 2 J^T r, split as the unknowns. False when
// a block is not evaluable.
template <int B>
bool block_arrow_cost(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                      const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, double& cost,
                      Eigen::VectorXd* g_s, std::vector<typename BlockArrowProblemT<B>::BlockVector>* g_b,
                      int* residual_count = nullptr);

// False when a block is not evaluable.
template <int B>
bool linearise_block_arrow(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                           const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, BlockArrowSystem<B>& sys);

// The undamped Schur complement U - sum W_b V_b^-1 W_b^T on the shared unknowns (the
// inverse information of x_s with the blocks marginalised).
template <int B>
Eigen::MatrixXd schur_complement(const BlockArrowSystem<B>& sys);

// Minimises F from (xs, xb), in place. `start_cost`, when given, is F at the start (the
// caller checked it); otherwise it is evaluated, and NumericalError is thrown when the
// start is not evaluable.
template <int B>
LmReport solve_block_arrow(const BlockArrowProblemT<B>& p, Eigen::VectorXd& xs,
                           std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb, const LmSettings& settings = {},
                           const double* start_cost = nullptr);

// Largest disagreement between the problem's analytic Jacobians at (xs, xb) and central
// differences through shared_plus / block_plus, per column relative to the column's
// largest entry (columns too small to difference above roundoff are left out). For tests.
template <int B>
double block_arrow_jacobian_error(const BlockArrowProblemT<B>& p, const Eigen::VectorXd& xs,
                                  const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb);

// Test seam: when set, called with every problem solve_block_arrow is given, at its start
// (e.g. to check each caller's Jacobians on real data). Not thread-safe; empty by default.
template <int B>
using BlockArrowObserver = std::function<void(const BlockArrowProblemT<B>&, const Eigen::VectorXd& xs,
                                              const std::vector<typename BlockArrowProblemT<B>::BlockVector>& xb)>;
template <int B>
void set_block_arrow_observer(BlockArrowObserver<B> observer);

// Extra smooth term over the flattened unknowns [x_s, x_0, x_1, ...]: returns its value
// and adds its gradient to `grad`.
using ExtraTerm = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

// NLopt LD_LBFGS polish of sum |r_b|^2 (+ extra) for a problem stored as plain vectors
// (no plus). Keeps x on roundoff_limited / forced_stop. Returns the number of evaluations;
// the result is kept only if it lowers the objective.
int polish_block_arrow_nlopt(const BlockArrowProblem& p, Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb,
                             int max_evaluations, const ExtraTerm& extra = nullptr);

}  // namespace decal

// The block-arrow LM (core/solve/block_arrow_lm.h): a small bundle-like problem with a
// known minimum, the Schur complement against a dense solve (both layouts: dynamic and
// fixed-size blocks, with residual groups of no block unknowns), the stopping rules, and
// the analytic Jacobians of every caller (projective correction, distortion fit,
// refinement, OpenCV-8 fit, implied rotation) against central differences on real problems.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "core/camera/registry.h"
#include "core/calibrate/opencv_fit.h"
#include "core/camera/rational.h"
#include "core/correction/projective.h"
#include "core/error.h"
#include "core/sim/simulate.h"
#include "core/solve/block_arrow_lm.h"
#include "core/solve/distortion_fit.h"
#include "core/solve/refine_lm.h"
#include "support/zhang_synthetic.h"
#include "core/calibrate/implied_rotation.h"

using namespace decal;

namespace {

// Bundle-like: board points p_j seen in views b as q_bj = s R(theta) p_j + o_b. Shared
// unknowns (s, theta), one 2-vector o_b per view; noise-free, so the minimum is the truth.
struct Similarity {
  std::vector<Eigen::Vector2d> points;
  std::vector<std::vector<Eigen::Vector2d>> observed;
  double s = 1.3, theta = 0.4;
  std::vector<Eigen::Vector2d> offsets;

  explicit Similarity(int views) {
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x) points.emplace_back(x - 2.0, y - 1.5);
    for (int b = 0; b < views; ++b) {
      offsets.emplace_back(3.0 * std::cos(b), -2.0 + 0.7 * b);
      std::vector<Eigen::Vector2d> q;
      for (const auto& p : points) q.push_back(s * (Eigen::Rotation2Dd(theta) * p) + offsets.back());
      observed.push_back(q);
    }
  }
  BlockArrowProblem problem() const {
    BlockArrowProblem pr;
    pr.n_shared = 2;
    pr.block_sizes.assign(observed.size(), 2);
    pr.residuals = [this](int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& xb, Eigen::VectorXd& r,
                          Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) {
      const int n = int(points.size());
      r.resize(2 * n);
      if (Js) Js->resize(2 * n, 2);
      if (Jb) Jb->resize(2 * n, 2);
      const Eigen::Rotation2Dd R(xs[1]);
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector2d Rp = R * points[j];
        r.segment<2>(2 * j) = xs[0] * Rp + xb - observed[b][j];
        if (Js) {
          Js->block<2, 1>(2 * j, 0) = Rp;
          Js->block<2, 1>(2 * j, 1) = xs[0] * Eigen::Vector2d(-Rp.y(), Rp.x());
        }
        if (Jb) Jb->block<2, 2>(2 * j, 0).setIdentity();
      }
      return true;
    };
    return pr;
  }
};

// A random linear block-arrow problem r_b = A_b x_s + C_b x_b - y_b (plus, with dynamic
// blocks, a group r = A x_s - y of no block unknowns), its dense Jacobian and right side.
template <int B>
struct Linear {
  static constexpr int kShared = 4, kRows = 15, kBlocks = 5;
  static constexpr int kBlock = B == Eigen::Dynamic ? 8 : B;
  std::vector<Eigen::MatrixXd> A, C;
  std::vector<Eigen::VectorXd> y;
  std::vector<int> sizes;
  Linear() {
    std::mt19937 rng(11);
    std::normal_distribution<double> n01;
    auto random = [&](int r, int c) {
      Eigen::MatrixXd M(r, c);
      for (int i = 0; i < M.size(); ++i) M.data()[i] = n01(rng);
      return M;
    };
    for (int b = 0; b < kBlocks; ++b) {
      sizes.push_back(kBlock);
      A.push_back(random(kRows, kShared));
      C.push_back(random(kRows, kBlock));
      y.push_back(random(kRows, 1));
    }
    if (B == Eigen::Dynamic) {
      sizes.push_back(0);
      A.push_back(random(kRows, kShared));
      C.push_back(Eigen::MatrixXd(kRows, 0));
      y.push_back(random(kRows, 1));
    }
  }
  BlockArrowProblemT<B> problem() const {
    BlockArrowProblemT<B> p;
    p.n_shared = kShared;
    p.block_sizes = sizes;
    p.residuals = [this](int b, const Eigen::VectorXd& xs, const typename BlockArrowProblemT<B>::BlockVector& xb,
                         Eigen::VectorXd& r, Eigen::MatrixXd* Js, typename BlockArrowProblemT<B>::BlockJacobian* Jb) {
      r = A[b] * xs - y[b];
      if (sizes[b] > 0) r += C[b] * xb;
      if (Js) *Js = A[b];
      if (Jb) *Jb = C[b];
      return true;
    };
    return p;
  }
  std::vector<typename BlockArrowProblemT<B>::BlockVector> zero_blocks() const {
    std::vector<typename BlockArrowProblemT<B>::BlockVector> xb;
    for (int s : sizes) xb.push_back(BlockArrowProblemT<B>::BlockVector::Zero(s));
    return xb;
  }
  Eigen::MatrixXd dense_jacobian() const {
    int rows = 0, cols = kShared;
    for (size_t b = 0; b < sizes.size(); ++b) rows += kRows, cols += sizes[b];
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, cols);
    int c = kShared;
    for (size_t b = 0; b < sizes.size(); ++b) {
      J.block(b * kRows, 0, kRows, kShared) = A[b];
      J.block(b * kRows, c, kRows, sizes[b]) = C[b];
      c += sizes[b];
    }
    return J;
  }
  Eigen::VectorXd dense_rhs() const {
    Eigen::VectorXd r(kRows * y.size());
    for (size_t b = 0; b < y.size(); ++b) r.segment(b * kRows, kRows) = y[b];
    return r;
  }
};

template <int B>
void check_against_dense() {
  const Linear<B> L;
  const auto p = L.problem();
  const Eigen::MatrixXd J = L.dense_jacobian();
  // The Schur complement is the inverse of the shared block of (J^T J)^-1.
  BlockArrowSystem<B> sys;
  REQUIRE(linearise_block_arrow(p, Eigen::VectorXd::Zero(L.kShared), L.zero_blocks(), sys));
  CHECK(sys.residual_count == J.rows());
  const Eigen::MatrixXd S = schur_complement(sys);
  const Eigen::MatrixXd cov = (J.transpose() * J).inverse().topLeftCorner(L.kShared, L.kShared);
  CHECK((S.inverse() - cov).cwiseAbs().maxCoeff() < 1e-12 * cov.cwiseAbs().maxCoeff());
  // LM from 0 ends at the dense least-squares solution.
  const Eigen::VectorXd x = J.colPivHouseholderQr().solve(L.dense_rhs());
  Eigen::VectorXd xs = Eigen::VectorXd::Zero(L.kShared);
  auto xb = L.zero_blocks();
  LmSettings lm;
  lm.relative_tolerance = 1e-15;
  const LmReport rep = solve_block_arrow(p, xs, xb, lm);
  CHECK(rep.converged);
  CHECK((xs - x.head(L.kShared)).cwiseAbs().maxCoeff() < 1e-7);  // F is flat to rounding there
  int c = L.kShared;
  for (size_t b = 0; b < xb.size(); ++b) {
    for (int k = 0; k < L.sizes[b]; ++k) CHECK(xb[b][k] == Approx(x[c + k]).margin(1e-7));
    c += L.sizes[b];
  }
  CHECK(rep.cost_after == Approx((J * x - L.dense_rhs()).squaredNorm()).epsilon(1e-12));
}

}  // namespace

TEST_CASE("block-arrow LM finds the known minimum of a bundle-like problem", "[solve]") {
  const Similarity sim(6);
  const auto p = sim.problem();
  CHECK(block_arrow_jacobian_error(p, Eigen::Vector2d(1.1, 0.2), std::vector<Eigen::VectorXd>(6, Eigen::Vector2d(1, 2))) <
        1e-8);
  for (auto damping : {LmSettings::Damping::MarquardtOffset, LmSettings::Damping::MarquardtFloor,
                       LmSettings::Damping::Levenberg}) {
    Eigen::VectorXd xs = Eigen::Vector2d(1.0, 0.0);
    std::vector<Eigen::VectorXd> xb(6, Eigen::Vector2d::Zero());
    LmSettings lm;
    lm.damping = damping;
    const LmReport rep = solve_block_arrow(p, xs, xb, lm);
    CHECK(rep.converged);
    CHECK(rep.steps > 1);
    CHECK(rep.cost_before > 10);
    CHECK(rep.cost_after < 1e-20);
    CHECK(rep.residual_count == 6 * 40);
    CHECK(xs[0] == Approx(1.3).margin(1e-10));
    CHECK(xs[1] == Approx(0.4).margin(1e-10));
    for (int b = 0; b < 6; ++b) CHECK((xb[b] - sim.offsets[b]).norm() < 1e-10);
  }
}

TEST_CASE("block-arrow LM: the Schur complement and the solution equal a dense solve", "[solve]") {
  SECTION("dynamic blocks and a residual group") { check_against_dense<Eigen::Dynamic>(); }
  SECTION("fixed-size blocks of 6") { check_against_dense<6>(); }
}

TEST_CASE("block-arrow LM stopping rules", "[solve]") {
  const Similarity sim(4);
  const auto p = sim.problem();
  auto start = [&](Eigen::VectorXd& xs, std::vector<Eigen::VectorXd>& xb) {
    xs = Eigen::Vector2d(1.0, 0.0);
    xb.assign(4, Eigen::Vector2d::Zero());
  };
  Eigen::VectorXd xs;
  std::vector<Eigen::VectorXd> xb;
  SECTION("the iteration cap is not convergence") {
    start(xs, xb);
    LmSettings lm;
    lm.max_iterations = 2;
    const LmReport rep = solve_block_arrow(p, xs, xb, lm);
    CHECK(rep.iterations == 2);
    CHECK(rep.steps == 2);
    CHECK_FALSE(rep.converged);
  }
  SECTION("a step lowering F by less than the relative tolerance stops") {
    start(xs, xb);
    LmSettings lm;
    lm.relative_tolerance = 1.0;  // every decrease is at most F
    const LmReport rep = solve_block_arrow(p, xs, xb, lm);
    CHECK(rep.steps == 1);
    CHECK(rep.converged);
    CHECK(rep.cost_after < rep.cost_before);
  }
  SECTION("a step shorter than the step tolerance stops") {
    start(xs, xb);
    LmSettings lm;
    lm.step_tolerance = 1e3;
    CHECK(solve_block_arrow(p, xs, xb, lm).steps == 1);
  }
  SECTION("at the minimum: no step, converged") {
    xs = Eigen::Vector2d(1.3, 0.4);
    xb.assign(sim.offsets.begin(), sim.offsets.end());
    const LmReport rep = solve_block_arrow(p, xs, xb, {});
    CHECK(rep.converged);
    CHECK(rep.steps == 0);
    CHECK(rep.cost_after == rep.cost_before);
    // a least-squares minimum with residuals: the predicted decrease stops it before a cost evaluation
    const Linear<6> L;
    Eigen::VectorXd ls = Eigen::VectorXd::Zero(L.kShared);
    auto lb = L.zero_blocks();
    solve_block_arrow(L.problem(), ls, lb, {});
    LmSettings lm;
    lm.stop_on_predicted = true;
    lm.relative_tolerance = 1e-12;
    int evaluations = 0;
    auto lp = L.problem();
    lp.cost = [&](const Eigen::VectorXd& a, const std::vector<Eigen::Matrix<double, 6, 1>>& b, double& c) {
      ++evaluations;
      return block_arrow_cost(L.problem(), a, b, c, nullptr, nullptr);
    };
    const double c0 = solve_block_arrow(lp, ls, lb, lm).cost_after;
    const LmReport again = solve_block_arrow(lp, ls, lb, lm, &c0);
    CHECK(again.converged);
    CHECK(again.steps == 0);
    CHECK(again.iterations == 1);
    evaluations = 0;
    solve_block_arrow(lp, ls, lb, lm, &c0);
    CHECK(evaluations == 0);
  }
  SECTION("inadmissible shared unknowns are never evaluated") {
    start(xs, xb);
    auto q = p;
    q.admissible = [](const Eigen::VectorXd& x) { return x[0] <= 1.2; };  // the minimum (1.3) is out
    const LmReport rep = solve_block_arrow(q, xs, xb, {});
    CHECK(rep.converged);
    CHECK(xs[0] <= 1.2);
    CHECK(rep.cost_after < rep.cost_before);
  }
  SECTION("a start that cannot be evaluated throws") {
    start(xs, xb);
    auto q = p;
    q.residuals = [](int, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&, Eigen::MatrixXd*,
                     Eigen::MatrixXd*) { return false; };
    CHECK_THROWS_AS(solve_block_arrow(q, xs, xb, {}), NumericalError);
  }
}

TEST_CASE("every caller's analytic Jacobians match central differences", "[solve]") {
  // Each problem handed to the solver is checked at its start.
  int calls_dynamic = 0, calls_pose = 0;
  double worst_dynamic = 0, worst_pose = 0;
  set_block_arrow_observer<Eigen::Dynamic>([&](const BlockArrowProblem& p, const Eigen::VectorXd& xs,
                                               const std::vector<Eigen::VectorXd>& xb) {
    ++calls_dynamic;
    worst_dynamic = std::max(worst_dynamic, block_arrow_jacobian_error(p, xs, xb));
  });
  set_block_arrow_observer<6>([&](const BlockArrowProblemT<6>& p, const Eigen::VectorXd& xs,
                                  const std::vector<Eigen::Matrix<double, 6, 1>>& xb) {
    ++calls_pose;
    worst_pose = std::max(worst_pose, block_arrow_jacobian_error(p, xs, xb));
  });
  struct Unset {
    ~Unset() {
      set_block_arrow_observer<Eigen::Dynamic>(nullptr);
      set_block_arrow_observer<6>(nullptr);
    }
  } unset;

  const Board board = make_uniform_board(8, 10, 25, "mm");
  SimulationSpec spec = default_spec(Lens::Stereographic, 750, 640, 480, board);
  spec.principal_point = {318, 243};
  spec.distortion_centre = {295, 267};
  spec.noise_px = 0.1;
  spec.seed = 2;
  spec.n_images = 5;
  spec.n_test_images = 0;
  const Simulation sim = simulate(spec);
  const Observations obs = observations_of(sim.train, board);

  SECTION("projective correction (whitened and exact forms, J_FL) and its families") {
    ProjectiveOptions po;
    po.terms = 2;
    po.focal_weight = 1.0;
    const ProjectiveCorrection pc = correct_projective(board, obs, {640, 480}, po);
    po.focal_weight = 0;
    po.family = "poly-r2-r4";
    correct_projective(board, obs, {640, 480}, po);
    // the rational closed form's two least squares (undistorted, then distorted side)
    std::vector<cv::Point2d> qd, qo;
    for (size_t v = 0; v < obs.views.size(); ++v)
      for (int i = int(v) % 3; i < board.size(); i += 3)  // a third of the pairs: fewer differences
        if (obs.views[v].present(i)) qd.push_back(obs.views[v].points[i]), qo.push_back(pc.corrected.views[v].points[i]);
    RationalModel start;
    start.set_centre(pc.model->centre());
    fit_distortion(start, qd, qo, {640, 480});
    CHECK(calls_dynamic > 10);
    CHECK(worst_dynamic < 1e-4);
  }
  SECTION("refinement (poses, Pixel-domain model with its centre, the board's bow) and the OpenCV-8 fit") {
    Calibration truth;
    truth.camera.K = cv::Matx33d(700, 0.3, 322, 0, 702, 238, 0, 0, 1);
    truth.camera.distortion = make_distortion_model("division", {-0.25, 0.02}, DistortionModel::Domain::Pixel, {316, 246});
    const auto s = test::make_synthetic(truth, test::synthetic_poses(5, 6), 0.2, 1);
    cv::Matx33d K = truth.camera.K;
    auto model = truth.camera.distortion->clone();
    auto poses = s.poses;
    BoardWarp warp = BoardWarp::for_board(s.board);
    warp.kx = 0.3;
    warp.ky = -0.2;
    LmOptions o;
    o.refine_centre = true;
    o.board_warp = &warp;
    o.refine_board_warp = true;
    refine_lm(s.board, s.obs, K, model.get(), poses, o);
    CHECK(calls_pose == 1);
    CHECK(worst_pose < 1e-4);
    Calibration cal;
    cal.camera.K = K;
    cal.camera.distortion = std::move(model);
    fit_opencv8(cal, s.obs);
    CHECK(calls_dynamic == 1);
    CHECK(worst_dynamic < 1e-4);
  }
  SECTION("implied rotation") {
    // Inliers only: beyond the Huber scale the weights are IRLS's, held fixed in the
    // Jacobian (not the derivative of the reweighted residual).
    std::mt19937 rng(3);
    std::normal_distribution<double> n01;
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.01, 0.02, -0.005), R);
    std::vector<cv::Vec3d> a, b;
    for (int i = 0; i < 60; ++i) {
      const cv::Vec3d v = cv::normalize(cv::Vec3d(0.3 * n01(rng), 0.3 * n01(rng), 1.0));
      a.push_back(v);
      b.push_back(cv::normalize(R * v + cv::Vec3d(1e-2 * n01(rng), 1e-2 * n01(rng), 0)));
    }
    fit_implied_rotation(a, b);
    CHECK(calls_dynamic == 1);
    CHECK(worst_dynamic < 1e-4);
  }
}

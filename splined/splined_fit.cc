// The least squares of core/calibrate/splined_fit.h on libmrcal: fx fy cx cy from the pure
// stereographic law, then the knots of LENSMODEL_SPLINED_STEREOGRAPHIC through mrcal_project
// and its gradient.
//
// A dense Levenberg-Marquardt, not core/solve/block_arrow_lm.h: every residual depends on the
// one parameter block (2 Nx Ny ~ 300 knot values, ~400 samples), there are no per-view blocks
// for the arrow to exploit, and the normal equations are one dense ~300 x 300 Cholesky (built
// from the sparse J and regularisation). With the core fixed, q is linear in the knots (u is
// fixed by the rays), so it converges in 2-3 steps; LM's damping guards the steps all the same.
#include "splined/splined_fit.h"

#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "core/error.h"

extern "C" {  // mrcal.h has no extern "C" guard of its own
#include <mrcal/mrcal.h>
}

namespace decal::splined {
namespace {

// The regularisation, in px per (f * knot value): a bending penalty (second differences of
// the knots along x and along y), which leaves the surface free where samples constrain it
// and continues it linearly where none reach; and a tiny ridge that fixes the gauge (a
// constant or a slope of du equals a change of c or f).
constexpr double kBending = 1e-3;
constexpr double kRidge = 1e-6;
constexpr int kMaxIterations = 50;

std::vector<mrcal_point3_t> rays_of(const std::vector<RaySample>& s) {
  std::vector<mrcal_point3_t> p(s.size());
  for (size_t i = 0; i < s.size(); ++i) p[i] = {{s[i].ray[0], s[i].ray[1], s[i].ray[2]}};
  return p;
}

struct Problem {
  mrcal_lensmodel_t model;
  int n_params = 0;
  std::vector<mrcal_point3_t> rays;
  const std::vector<RaySample>* samples = nullptr;
  Eigen::SparseMatrix<double> reg;  // regularisation rows over the knots (px per knot value)
  Eigen::MatrixXd reg_tr;           // reg^T reg, their constant part of the normal equations

  // Residuals (projections - pixels, then reg * knots); J of the pixel rows w.r.t. the
  // knots when asked.
  // (Each pixel depends on 4 x 4 knots: J is sparse.)
  bool evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::SparseMatrix<double>* J) const {
    const size_t n = rays.size();
    std::vector<mrcal_point2_t> q(n);
    std::vector<double> dq(J ? n * 2 * n_params : 0);
    if (!mrcal_project(q.data(), nullptr, J ? dq.data() : nullptr, rays.data(), static_cast<int>(n), &model, x.data()))
      return false;
    const int n_knots = n_params - 4;
    r.resize(2 * n + reg.rows());
    for (size_t i = 0; i < n; ++i) {
      r[2 * i] = q[i].x - (*samples)[i].pixel.x;
      r[2 * i + 1] = q[i].y - (*samples)[i].pixel.y;
    }
    r.tail(reg.rows()) = reg * x.tail(n_knots);
    if (!r.allFinite()) return false;
    if (J) {
      // Columns of the knots only: the core stays at the stereographic start (see above).
      std::vector<Eigen::Triplet<double>> t;
      for (size_t row = 0; row < 2 * n; ++row)
        for (int k = 0; k < n_knots; ++k)
          if (const double v = dq[row * n_params + 4 + k]; v != 0) t.emplace_back(static_cast<int>(row), k, v);
      J->resize(static_cast<Eigen::Index>(2 * n), n_knots);
      J->setFromTriplets(t.begin(), t.end());
    }
    return true;
  }
};

// kBending's second differences and kRidge's identity, scaled by f0 (px per knot value).
// Knot (ix, iy), component c (0: du_x, 1: du_y) is intrinsic 4 + 2 (iy nx + ix) + c.
Eigen::SparseMatrix<double> regularisation(int nx, int ny, double f0, double bending, double ridge) {
  const int n_knots = 2 * nx * ny;
  std::vector<Eigen::Triplet<double>> t;
  int row = 0;
  const auto at = [&](int ix, int iy, int c) { return 2 * (iy * nx + ix) + c; };
  for (int c = 0; c < 2; ++c)
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix)
        for (int axis = 0; axis < 2; ++axis) {
          const int dx = axis == 0, dy = axis == 1;
          if (ix - dx < 0 || ix + dx >= nx || iy - dy < 0 || iy + dy >= ny) continue;
          t.emplace_back(row, at(ix - dx, iy - dy, c), bending * f0);
          t.emplace_back(row, at(ix, iy, c), -2 * bending * f0);
          t.emplace_back(row, at(ix + dx, iy + dy, c), bending * f0);
          ++row;
        }
  for (int k = 0; k < n_knots; ++k) t.emplace_back(row++, k, ridge * f0);
  Eigen::SparseMatrix<double> R(row, n_knots);
  R.setFromTriplets(t.begin(), t.end());
  return R;
}

// fx, cx (and fy, cy) of the pure stereographic law q = f u + c, by linear least squares.
Eigen::Vector4d stereographic_core(const std::vector<RaySample>& s) {
  Eigen::MatrixXd A(s.size(), 2);
  Eigen::MatrixXd b(s.size(), 2);
  Eigen::MatrixXd uy(s.size(), 2);
  for (size_t i = 0; i < s.size(); ++i) {
    const double k = 2 / (cv::norm(s[i].ray) + s[i].ray[2]);  // u = k (X, Y)
    A.row(i) << k * s[i].ray[0], 1;
    uy.row(i) << k * s[i].ray[1], 1;
    b.row(i) << s[i].pixel.x, s[i].pixel.y;
  }
  const Eigen::Vector2d x = A.colPivHouseholderQr().solve(b.col(0));
  const Eigen::Vector2d y = uy.colPivHouseholderQr().solve(b.col(1));
  return {x[0], y[0], x[1], y[1]};
}

}  // namespace

SplinedFit fit_splined(const SplinedFitProblem& p) {
  if (p.fit.empty() || p.check.empty()) throw NumericalError("splined fit: no usable sample in the observed region");
  SplinedFit out;
  out.config = p.config;
  Problem pr;
  const std::string name = p.config.lensmodel();
  if (!mrcal_lensmodel_from_name(&pr.model, name.c_str()))
    throw NumericalError("splined fit: libmrcal does not know " + name);
  pr.n_params = mrcal_lensmodel_num_params(&pr.model);
  pr.rays = rays_of(p.fit);
  pr.samples = &p.fit;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(pr.n_params);
  x.head<4>() = stereographic_core(p.fit);
  if (!x.head<4>().allFinite() || !(x[0] > 0) || !(x[1] > 0))
    throw NumericalError("splined fit: no stereographic start from the observed region");
  pr.reg = regularisation(p.config.nx, p.config.ny, 0.5 * (x[0] + x[1]), kBending, kRidge);
  pr.reg_tr = Eigen::MatrixXd(Eigen::SparseMatrix<double>(pr.reg.transpose() * pr.reg));
  const Eigen::Index n_data = 2 * static_cast<Eigen::Index>(p.fit.size());

  Eigen::VectorXd r, r_try;
  Eigen::SparseMatrix<double> J;
  if (!pr.evaluate(x, r, &J)) throw NumericalError("splined fit: mrcal_project failed at the start");
  double cost = r.squaredNorm(), lambda = 1e-6;
  bool converged = false;
  while (!converged && out.iterations < kMaxIterations) {
    ++out.iterations;
    const Eigen::MatrixXd H = pr.reg_tr + Eigen::MatrixXd(Eigen::SparseMatrix<double>(J.transpose() * J));
    const Eigen::VectorXd g = J.transpose() * r.head(n_data) + pr.reg.transpose() * r.tail(pr.reg.rows());
    bool accepted = false;
    while (lambda < 1e12) {
      Eigen::MatrixXd A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd dx = A.llt().solve(-g);  // SPD: the ridge makes it definite
      Eigen::VectorXd x_try = x;
      x_try.tail(dx.size()) += dx;
      if (dx.allFinite() && pr.evaluate(x_try, r_try, nullptr) && r_try.squaredNorm() < cost) {
        const double gain = cost - r_try.squaredNorm();
        x = x_try;
        cost = r_try.squaredNorm();
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        converged = gain <= 1e-12 * cost;
        break;
      }
      lambda *= 10;
    }
    if (!accepted) break;
    if (!pr.evaluate(x, r, &J)) throw NumericalError("splined fit: mrcal_project failed");
  }

  // Figures over every sample of the observed region.
  const std::vector<mrcal_point3_t> rays = rays_of(p.check);
  std::vector<mrcal_point2_t> q(rays.size());
  if (!mrcal_project(q.data(), nullptr, nullptr, rays.data(), static_cast<int>(rays.size()), &pr.model, x.data()))
    throw NumericalError("splined fit: mrcal_project failed on the observed region");
  double sum = 0, mx = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    const double e = std::hypot(q[i].x - p.check[i].pixel.x, q[i].y - p.check[i].pixel.y);
    if (!std::isfinite(e)) throw NumericalError("splined fit: a non-finite projection in the observed region");
    sum += e * e;
    mx = std::max(mx, e);
  }
  out.intrinsics.assign(x.data(), x.data() + x.size());
  out.rms_px = std::sqrt(sum / q.size());
  out.max_px = mx;
  out.samples = static_cast<int>(q.size());
  return out;
}

}  // namespace decal::splined

// Entry point of libdecal_splined.so for core/calibrate/splined_fit.cc (loaded only when a
// splined .cameramodel is written). Exceptions (NumericalError) pass through: both sides share libdecal_core and libstdc++.
extern "C" void decal_splined_fit_entry(const decal::SplinedFitProblem* problem, decal::SplinedFit* fit) {
  *fit = decal::splined::fit_splined(*problem);
}

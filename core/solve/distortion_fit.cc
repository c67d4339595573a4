#include "core/solve/distortion_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/solve/block_arrow_lm.h"
#include "core/error.h"

namespace decal {
namespace {

using Mat66 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// chi(alpha x + beta) = T chi(x) for the lifting chi = [x^2, xy, y^2, x, y, 1].
Mat66 lifting_of_affine(double a, double b1, double b2) {
  Mat66 T;
  T << a * a, 0, 0, 2 * a * b1, 0, b1 * b1,
       0, a * a, 0, a * b2, a * b1, b1 * b2,
       0, 0, a * a, 0, 2 * a * b2, b2 * b2,
       0, 0, 0, a, 0, b1,
       0, 0, 0, 0, a, b2,
       0, 0, 0, 0, 0, 1;
  return T;
}

struct Hartley {
  double mx = 0, my = 0, s = 1;  // normalised = (p - m) * s
};

Hartley hartley(const std::vector<Eigen::Vector2d>& p) {
  Hartley h;
  for (const auto& v : p) { h.mx += v.x(); h.my += v.y(); }
  h.mx /= p.size();
  h.my /= p.size();
  double r2 = 0;
  for (const auto& v : p) r2 += (v.x() - h.mx) * (v.x() - h.mx) + (v.y() - h.my) * (v.y() - h.my);
  const double rms = std::sqrt(r2 / p.size());
  h.s = rms > 0 ? std::sqrt(2.0) / rms : 1.0;
  return h;
}

// Block-arrow problem with only shared unknowns: pairs in chunks of kChunk, blocks of size 0.
constexpr int kChunk = 256;

}  // namespace

RationalModel::MatrixA rational_closed_form(const std::vector<cv::Point2d>& q_d, const std::vector<cv::Point2d>& q_o,
                                            const cv::Point2d& c) {
  const size_t n = q_d.size();
  if (n < 9 || q_o.size() != n) throw NumericalError("rational fit: needs at least 9 point pairs");
  const double L = 1000.0;
  std::vector<Eigen::Vector2d> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = Eigen::Vector2d((q_d[i].x - c.x) / L, (q_d[i].y - c.y) / L);
    y[i] = Eigen::Vector2d((q_o[i].x - c.x) / L, (q_o[i].y - c.y) / L);
  }
  const Hartley hx = hartley(x), hy = hartley(y);
  // W (eq. 34) in normalised coordinates x' = s(x - m), y' = s(y - m): for a' = rows of A'
  //   -chi(x')^T a'_1 + u' chi(x')^T a'_3 = 0,  -chi(x')^T a'_2 + v' chi(x')^T a'_3 = 0.
  Eigen::MatrixXd W(2 * n, 18);
  W.setZero();
  for (size_t i = 0; i < n; ++i) {
    const double xx = hx.s * (x[i].x() - hx.mx), xy = hx.s * (x[i].y() - hx.my);
    const Vec6 chi = (Vec6() << xx * xx, xx * xy, xy * xy, xx, xy, 1.0).finished();
    const double u = hy.s * (y[i].x() - hy.mx), v = hy.s * (y[i].y() - hy.my);
    W.block<1, 6>(2 * i, 0) = -chi.transpose();
    W.block<1, 6>(2 * i, 12) = u * chi.transpose();
    W.block<1, 6>(2 * i + 1, 6) = -chi.transpose();
    W.block<1, 6>(2 * i + 1, 12) = v * chi.transpose();
  }
  // Smallest right singular vector via the 18x18 normal matrix (W^T W is well conditioned
  // after the normalisation; its eigenvector of the smallest eigenvalue).
  const Eigen::Matrix<double, 18, 18> WtW = W.transpose() * W;
  Eigen::JacobiSVD<Eigen::Matrix<double, 18, 18>> svd(WtW, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 18, 1> a = svd.matrixV().col(17);
  RationalModel::MatrixA An;
  for (int i = 0; i < 18; ++i) An.data()[i] = a[i];
  // Back to x, y: chi(x') = T chi(x) with x' = s x - s m; y = S^-1 y'_h.
  const Mat66 T = lifting_of_affine(hx.s, -hx.s * hx.mx, -hx.s * hx.my);
  Eigen::Matrix3d Sinv;
  Sinv << 1.0 / hy.s, 0, hy.mx, 0, 1.0 / hy.s, hy.my, 0, 0, 1;
  RationalModel::MatrixA A = Sinv * An * T;
  if (std::abs(A(2, 5)) < 1e-300) throw NumericalError("rational fit: the centre maps to infinity (a36 = 0)");
  A /= A(2, 5);
  return A;
}

void distorted_side_errors(const DistortionModel& m, const std::vector<cv::Point2d>& q_d,
                           const std::vector<cv::Point2d>& q_o, double& rms, double& max, int& failures) {
  double s2 = 0;
  max = 0;
  failures = 0;
  int n = 0;
  for (size_t i = 0; i < q_d.size(); ++i) {
    auto d = m.distort(q_o[i]);
    if (!d) { ++failures; continue; }
    const double e = std::hypot(d->x - q_d[i].x, d->y - q_d[i].y);
    s2 += e * e;
    max = std::max(max, e);
    ++n;
  }
  rms = n ? std::sqrt(s2 / n) : 0.0;
}

namespace {

// LM of `model` on the distorted-side error over its parameters `free` (+ centre).
void fit_distorted_side(DistortionModel& model, const std::vector<cv::Point2d>& q_d, const std::vector<cv::Point2d>& q_o,
                        const std::vector<int>& free, bool fit_centre, int max_iterations) {
  const DistortionModel* diff = &model;
  const std::vector<double> p0 = model.params();
  const cv::Point2d c0 = model.centre();
  const int nf = int(free.size());
  const double kC = 100.0;  // centre unknowns in units of 100 px
  Eigen::VectorXd applied;  // set_params recomputes the valid region: only when xs changes
  auto apply = [&](const Eigen::VectorXd& xs) {
    if (applied.size() == xs.size() && applied == xs) return;
    applied = xs;
    std::vector<double> p = p0;
    for (int k = 0; k < nf; ++k) p[free[k]] = xs[k];
    model.set_params(p);
    if (fit_centre) model.set_centre({c0.x + kC * xs[nf], c0.y + kC * xs[nf + 1]});
  };
  BlockArrowProblem prob;
  prob.n_shared = nf + (fit_centre ? 2 : 0);
  const int nblocks = int((q_d.size() + kChunk - 1) / kChunk);
  prob.block_sizes.assign(nblocks, 0);
  prob.residuals = [&](int b, const Eigen::VectorXd& xs, const Eigen::VectorXd&, Eigen::VectorXd& r,
                       Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) {
    apply(xs);
    const size_t i0 = size_t(b) * kChunk, i1 = std::min(q_d.size(), i0 + kChunk);
    const int m = int(i1 - i0);
    r.resize(2 * m);
    if (Js) Js->resize(2 * m, prob.n_shared);
    if (Jb) Jb->resize(2 * m, 0);
    Eigen::Matrix2d Jc;
    Matrix2Xd Jp;
    for (int k = 0; k < m; ++k) {
      const size_t i = i0 + k;
      auto d = diff->distort_with_jacobians(q_o[i], nullptr, Js ? &Jp : nullptr, Js && fit_centre ? &Jc : nullptr);
      if (!d) return false;
      r[2 * k] = d->x - q_d[i].x;
      r[2 * k + 1] = d->y - q_d[i].y;
      if (Js) {
        for (int j = 0; j < nf; ++j) Js->block<2, 1>(2 * k, j) = Jp.col(free[j]);
        if (fit_centre) Js->block<2, 2>(2 * k, nf) = Jc * kC;
      }
    }
    return true;
  };
  Eigen::VectorXd xs = Eigen::VectorXd::Zero(prob.n_shared);
  for (int k = 0; k < nf; ++k) xs[k] = p0[free[k]];
  std::vector<Eigen::VectorXd> xb(nblocks, Eigen::VectorXd(0));
  LmSettings lm;
  lm.max_iterations = max_iterations;
  solve_block_arrow(prob, xs, xb, lm);
  apply(xs);
}

// LM of the rational model on eq. 35 (undistorted side) over the 17 entries a11..a35.
void fit_rational_eq35(RationalModel& model, const std::vector<cv::Point2d>& q_d, const std::vector<cv::Point2d>& q_o,
                       int max_iterations) {
  BlockArrowProblem prob;
  prob.n_shared = 17;
  const int nblocks = int((q_d.size() + kChunk - 1) / kChunk);
  prob.block_sizes.assign(nblocks, 0);
  Eigen::VectorXd applied;
  auto apply = [&](const Eigen::VectorXd& xs) {
    if (applied.size() == xs.size() && applied == xs) return;
    applied = xs;
    std::vector<double> p(18, 1.0);
    for (int k = 0; k < 17; ++k) p[k] = xs[k];
    model.set_params(p);
  };
  prob.residuals = [&](int b, const Eigen::VectorXd& xs, const Eigen::VectorXd&, Eigen::VectorXd& r,
                       Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) {
    apply(xs);
    const size_t i0 = size_t(b) * kChunk, i1 = std::min(q_d.size(), i0 + kChunk);
    const int m = int(i1 - i0);
    r.resize(2 * m);
    if (Js) Js->resize(2 * m, 17);
    if (Jb) Jb->resize(2 * m, 0);
    Matrix2Xd Jp;
    for (int k = 0; k < m; ++k) {
      const size_t i = i0 + k;
      auto u = model.undistort_with_jacobians(q_d[i], nullptr, Js ? &Jp : nullptr, nullptr);
      if (!u) return false;
      r[2 * k] = u->x - q_o[i].x;
      r[2 * k + 1] = u->y - q_o[i].y;
      if (Js) Js->block(2 * k, 0, 2, 17) = Jp.leftCols(17);
    }
    return true;
  };
  const auto p0 = model.params();
  Eigen::VectorXd xs(17);
  for (int k = 0; k < 17; ++k) xs[k] = p0[k];
  std::vector<Eigen::VectorXd> xb(nblocks, Eigen::VectorXd(0));
  LmSettings lm;
  lm.max_iterations = max_iterations;
  solve_block_arrow(prob, xs, xb, lm);
  apply(xs);
}

}  // namespace

DistortionFitResult fit_distortion_lm(DistortionModel& m, const std::vector<cv::Point2d>& q_d,
                                      const std::vector<cv::Point2d>& q_o, const DistortionFitOptions& options) {
  std::vector<int> free;
  for (int k = 0; k < int(m.params().size()); ++k)
    if (std::find(options.fixed_params.begin(), options.fixed_params.end(), k) == options.fixed_params.end())
      free.push_back(k);
  fit_distorted_side(m, q_d, q_o, free, options.fit_centre, options.max_iterations);
  DistortionFitResult res;
  int failures = 0;
  distorted_side_errors(m, q_d, q_o, res.rms_px, res.max_px, failures);
  if (failures) throw NumericalError("distortion fit: " + std::to_string(failures) + " corrected points not invertible");
  res.model = std::shared_ptr<DistortionModel>(m.clone());
  return res;
}

DistortionFitResult fit_distortion(const DistortionModel& start, const std::vector<cv::Point2d>& q_d,
                                   const std::vector<cv::Point2d>& q_o, cv::Size image_size,
                                   const DistortionFitOptions& options) {
  if (q_d.size() != q_o.size() || q_d.empty()) throw NumericalError("distortion fit: no point pairs");
  if (start.domain() != DistortionModel::Domain::Pixel)
    throw InputError("distortion fit: the decoupled method needs a Pixel-domain model");
  DistortionFitResult res;
  std::unique_ptr<DistortionModel> m = start.clone();
  double rmax_obs = 0;
  for (const auto& q : q_d) rmax_obs = std::max(rmax_obs, std::hypot(q.x - m->centre().x, q.y - m->centre().y));

  if (auto* rat = dynamic_cast<RationalModel*>(m.get())) {
    rat->set_A(rational_closed_form(q_d, q_o, rat->centre()));
    if (!(rat->valid_radius() > rmax_obs))
      throw NumericalError("rational fit: the closed-form map folds inside the observed region (valid radius " +
                           std::to_string(rat->valid_radius()) + " px < " + std::to_string(rmax_obs) + " px)");
    fit_rational_eq35(*rat, q_d, q_o, options.max_iterations);
    std::vector<int> free(17);
    for (int k = 0; k < 17; ++k) free[k] = k;
    fit_distorted_side(*rat, q_d, q_o, free, false, options.max_iterations);
    if (!(rat->valid_radius() > rmax_obs))
      throw NumericalError("rational fit folds inside the observed region (valid radius " +
                           std::to_string(rat->valid_radius()) + " px < " + std::to_string(rmax_obs) + " px)");
  } else {
    std::vector<int> free;
    for (int k = 0; k < int(m->params().size()); ++k)
      if (std::find(options.fixed_params.begin(), options.fixed_params.end(), k) == options.fixed_params.end())
        free.push_back(k);
    fit_distorted_side(*m, q_d, q_o, free, options.fit_centre, options.max_iterations);
  }
  // Image corners outside the valid region: a warning (the fit is fine where observed).
  const cv::Point2d corners[4] = {{0, 0}, {image_size.width - 1.0, 0}, {0, image_size.height - 1.0},
                                  {image_size.width - 1.0, image_size.height - 1.0}};
  for (const auto& q : corners)
    if (!m->undistort(q)) {
      res.warning = "the " + m->name() + " model is not valid (folds or diverges) at image corner (" +
                    std::to_string(int(q.x)) + "," + std::to_string(int(q.y)) + ")";
      break;
    }
  int failures = 0;
  distorted_side_errors(*m, q_d, q_o, res.rms_px, res.max_px, failures);
  if (failures) throw NumericalError("distortion fit: " + std::to_string(failures) + " corrected points not invertible");
  res.model = std::shared_ptr<DistortionModel>(std::move(m));
  return res;
}

}  // namespace decal

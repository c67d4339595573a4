#include "core/calibrate/opencv_fit.h"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "core/camera/opencv8.h"
#include "core/error.h"
#include "core/solve/block_arrow_lm.h"

namespace decal {

namespace {
constexpr int kGrid = 41;

// Residuals K * opencv8(x) - q in pixels for every sample; nullopt if one is invalid.
std::optional<Eigen::VectorXd> residuals(const cv::Matx33d& K, const OpenCV8Model& m,
                                         const std::vector<FitSample>& s) {
  Eigen::VectorXd r(2 * s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    const auto d = m.distort(s[i].ray);
    if (!d) return std::nullopt;
    const cv::Point2d q = apply_K(K, *d);
    r[2 * i] = q.x - s[i].pixel.x;
    r[2 * i + 1] = q.y - s[i].pixel.y;
  }
  return r;
}

void fill_figures(const cv::Matx33d& K, const OpenCV8Model& m, const std::vector<FitSample>& s, OpenCVFit& fit) {
  const auto r = residuals(K, m, s);
  if (!r) throw NumericalError("opencv8 fit: the fitted coefficients are not valid over the observed region");
  double sum = 0, mx = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double e2 = (*r)[2 * i] * (*r)[2 * i] + (*r)[2 * i + 1] * (*r)[2 * i + 1];
    sum += e2;
    mx = std::max(mx, std::sqrt(e2));
  }
  fit.rms_px = std::sqrt(sum / s.size());
  fit.max_px = mx;
  fit.samples = static_cast<int>(s.size());
}
}  // namespace

std::vector<FitSample> opencv_fit_samples(const Calibration& cal, const Observations& obs, int stride) {
  std::vector<cv::Point2f> pts;
  for (const auto& v : obs.views)
    for (size_t i = 0; i < v.points.size(); ++i)
      if (v.present(static_cast<int>(i))) pts.emplace_back(static_cast<float>(v.points[i].x), static_cast<float>(v.points[i].y));
  std::vector<FitSample> out;
  if (pts.size() < 3) return out;
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& p : hull) x0 = std::min(x0, double(p.x)), y0 = std::min(y0, double(p.y)), x1 = std::max(x1, double(p.x)), y1 = std::max(y1, double(p.y));
  std::vector<cv::Point2d> cand;
  for (int j = 0; j < kGrid; j += stride)
    for (int i = 0; i < kGrid; i += stride) {
      const cv::Point2d q(x0 + (x1 - x0) * i / (kGrid - 1), y0 + (y1 - y0) * j / (kGrid - 1));
      if (cv::pointPolygonTest(hull, cv::Point2f(float(q.x), float(q.y)), false) >= 0) cand.push_back(q);
    }
  for (const auto& p : hull) cand.emplace_back(p.x, p.y);
  for (const auto& q : cand) {
    const auto x = cal.unproject(q);
    if (x && std::isfinite(x->x) && std::isfinite(x->y)) out.push_back({q, *x});
  }
  return out;
}

OpenCVFit fit_opencv8(const Calibration& cal, const Observations& obs) {
  OpenCVFit fit;
  cv::Matx33d K0 = cal.camera.K;  // what OpenCV uses of camera_matrix: no skew
  K0(0, 1) = 0.0;
  const auto every = opencv_fit_samples(cal, obs);
  if (every.empty()) throw NumericalError("opencv8 fit: no usable sample in the observed region");
  // The fit runs on the 21 x 21 sub-grid and the hull (~400 samples for 8 smooth
  // coefficients, a quarter of the time; measured on a 110 deg fisheye: RMS over all
  // samples 0.0297 instead of 0.0287 px, max 0.16 instead of 0.23 px), the figures on all.
  auto s = opencv_fit_samples(cal, obs, 2);
  OpenCV8Model m;
  const DistortionModel* d = cal.camera.distortion.get();
  if (!d) {
    fit.exact = true;
  } else if (const auto same = d->opencv8_equivalent()) {  // the native map is a special case of OpenCV's
    m.set_params(*same);
    fit.exact = true;
  }
  if (fit.exact) {
    fit.coeffs = m.params();
    fill_figures(K0, m, every, fit);
    return fit;
  }
  Eigen::Matrix2d Kl;
  Kl << K0(0, 0), 0, 0, K0(1, 1);
  // Least squares over the coefficients `free` of `cur`: one residual group (a block of no
  // unknowns of its own) per sample, the pixel residual K0 * opencv8(x) - q.
  // `cur` follows the unknowns (set when they change).
  Eigen::VectorXd applied;
  auto problem = [&](OpenCV8Model& cur, const std::vector<int>& free) {
    BlockArrowProblem p;
    p.n_shared = static_cast<int>(free.size());
    p.block_sizes.assign(s.size(), 0);
    applied = Eigen::VectorXd::Zero(p.n_shared);
    for (size_t k = 0; k < free.size(); ++k) applied[Eigen::Index(k)] = cur.params()[free[k]];
    p.residuals = [&cur, &s, &Kl, &K0, &applied, free](int i, const Eigen::VectorXd& c, const Eigen::VectorXd&,
                                                        Eigen::VectorXd& r, Eigen::MatrixXd* J, Eigen::MatrixXd*) {
      if (!(applied == c)) {
        applied = c;
        std::vector<double> all = cur.params();
        for (size_t k = 0; k < free.size(); ++k) all[free[k]] = c[Eigen::Index(k)];
        cur.set_params(all);
      }
      Matrix2Xd Jk;
      const auto dd = cur.distort_with_jacobians(s[i].ray, nullptr, J ? &Jk : nullptr, nullptr);
      if (!dd) return false;
      const cv::Point2d q = apply_K(K0, *dd);
      r.resize(2);
      r[0] = q.x - s[i].pixel.x;
      r[1] = q.y - s[i].pixel.y;
      if (J) {
        J->resize(2, Eigen::Index(free.size()));
        for (size_t k = 0; k < free.size(); ++k) J->col(Eigen::Index(k)) = Kl * Jk.col(free[k]);
      }
      return true;
    };
    return p;
  };
  // Linear start: k1 k2 p1 p2 k3 with k4 = k5 = k6 = 0 (distort is linear in them there):
  // one Gauss-Newton step from 0.
  {
    const std::vector<int> lin = {0, 1, 2, 3, 4};
    const BlockArrowProblem p = problem(m, lin);
    std::vector<Eigen::VectorXd> none(s.size());
    BlockArrowSystem<Eigen::Dynamic> sys;
    linearise_block_arrow(p, Eigen::VectorXd::Zero(5), none, sys);
    const Eigen::VectorXd dk = sys.U.ldlt().solve(-sys.g);
    std::vector<double> c(8, 0.0);
    for (int i = 0; i < 5; ++i) c[lin[i]] = std::isfinite(dk[i]) ? dk[i] : 0.0;
    m.set_params(c);
  }
  // LM on all 8 (on the samples s, from m).
  const auto lm_on_all = [&] {
    BlockArrowProblem p = problem(m, {0, 1, 2, 3, 4, 5, 6, 7});
    OpenCV8Model trial;
    p.cost = [&](const Eigen::VectorXd& c, const std::vector<Eigen::VectorXd>&, double& cost) {
      trial.set_params(std::vector<double>(c.data(), c.data() + c.size()));
      const auto r = residuals(K0, trial, s);
      if (r) cost = r->squaredNorm();
      return bool(r);
  };
  const std::vector<double> c0 = m.params();
  Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(c0.data(), 8);
  std::vector<Eigen::VectorXd> none(s.size());
  double cost;
  if (!p.cost(c, none, cost)) cost = std::numeric_limits<double>::infinity();
  LmSettings lm;
  lm.max_iterations = 200;
  lm.relative_tolerance = 1e-14;
  lm.step_tolerance = 1e-14;  // absolute: the coefficients are O(1)
  lm.damping = LmSettings::Damping::MarquardtFloor;
  lm.damping_up = 4;
  lm.damping_up_bad = 10;
  lm.max_tries = 30;
  lm.accept_equal = true;
  solve_block_arrow(p, c, none, lm, &cost);
  m.set_params(std::vector<double>(c.data(), c.data() + 8));
  };
  lm_on_all();
  // Valid on the sub-grid but not between its samples (a denominator 1 + k4 r^2 + k5 r^4 + k6 r^6
  // crossing 0 near 90 degrees off the axis, as wide fisheyes reach): fitted again on every
  // sample from zero coefficients, valid everywhere, so the LM stays valid on all of them.
  if (!residuals(K0, m, every)) {
    s = every;
    m.set_params(std::vector<double>(8, 0.0));
    lm_on_all();
  }
  fit.coeffs = m.params();
  fill_figures(K0, m, every, fit);
  return fit;
}

}  // namespace decal

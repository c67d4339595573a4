#include "core/calibrate/fisheye_fit.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "core/calibrate/opencv_fit.h"
#include "core/camera/kannala_brandt.h"
#include "core/solve/block_arrow_lm.h"

namespace decal {

namespace {

// cv::fisheye's projection with the unknowns fx fy cx cy k1 k2 k3 k4.
struct Fisheye {
  cv::Matx33d K;
  KannalaBrandtModel kb;
  explicit Fisheye(const Eigen::VectorXd& p) : K(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1) {
    kb.set_params({p[4], p[5], p[6], p[7]});
  }
  // the pixel of ray x, with d q / d params (2x8) when J is given
  std::optional<cv::Point2d> project(const cv::Point2d& x, Eigen::MatrixXd* J) const {
    Matrix2Xd Jd;
    const auto m = kb.distort_with_jacobians(x, nullptr, J ? &Jd : nullptr, nullptr);
    if (!m) return std::nullopt;
    if (J) {
      J->setZero(2, 8);
      (*J)(0, 0) = m->x;
      (*J)(1, 1) = m->y;
      (*J)(0, 2) = 1;
      (*J)(1, 3) = 1;
      J->row(0).tail(4) = K(0, 0) * Jd.row(0);
      J->row(1).tail(4) = K(1, 1) * Jd.row(1);
    }
    return apply_K(K, *m);
  }
};

bool finite_params(const Eigen::VectorXd& p) { return p.allFinite() && p[0] > 0 && p[1] > 0; }

}  // namespace

std::optional<Calibration::FisheyeFit> fit_fisheye(const Calibration& cal, const Observations& obs) {
  const DistortionModel* d = cal.camera.distortion.get();
  const auto exact = d ? d->fisheye_equivalent() : std::nullopt;
  if (!exact && !(cal.incidence_range_deg && (*cal.incidence_range_deg)[1] >= kFisheyeFitDeg)) return std::nullopt;
  const auto every = opencv_fit_samples(cal, obs);
  if (every.empty()) return std::nullopt;
  Calibration::FisheyeFit fit;
  Eigen::VectorXd p(8);
  if (exact) {
    fit.exact = true;
    p << cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2), cal.camera.K(1, 2), (*exact)[0], (*exact)[1], (*exact)[2], (*exact)[3];
  } else {
    const auto s = opencv_fit_samples(cal, obs, 2);  // the fit on the sub-grid, the figures on all
    // linear start: D for the native fx fy cx cy
    p << cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2), cal.camera.K(1, 2), 0, 0, 0, 0;
    {
      Eigen::MatrixXd A(2 * s.size(), 4);
      Eigen::VectorXd b(2 * s.size());
      const Fisheye f0(p);
      int rows = 0;
      for (const auto& smp : s) {
        Eigen::MatrixXd J;
        const auto q = f0.project(smp.ray, &J);
        if (!q) continue;
        A.middleRows(rows, 2) = J.rightCols(4);
        b.segment(rows, 2) << smp.pixel.x - q->x, smp.pixel.y - q->y;
        rows += 2;
      }
      if (rows < 8) return std::nullopt;
      const Eigen::VectorXd dk = A.topRows(rows).colPivHouseholderQr().solve(b.head(rows));
      if (dk.allFinite()) p.tail(4) = dk;
    }
    BlockArrowProblem prob;
    prob.n_shared = 8;
    prob.block_sizes.assign(s.size(), 0);
    prob.residuals = [&s](int i, const Eigen::VectorXd& c, const Eigen::VectorXd&, Eigen::VectorXd& r,
                          Eigen::MatrixXd* J, Eigen::MatrixXd*) {
      if (!finite_params(c)) return false;
      const auto q = Fisheye(c).project(s[i].ray, J);
      if (!q) return false;
      r.resize(2);
      r << q->x - s[i].pixel.x, q->y - s[i].pixel.y;
      return true;
    };
    prob.admissible = finite_params;
    LmSettings lm;
    lm.max_iterations = 100;
    lm.relative_tolerance = 1e-12;
    lm.damping = LmSettings::Damping::MarquardtFloor;
    std::vector<Eigen::VectorXd> none(s.size());
    Eigen::VectorXd start = p;
    double cost = 0;
    if (block_arrow_cost(prob, p, none, cost, nullptr, nullptr)) solve_block_arrow(prob, p, none, lm, &cost);
    if (!finite_params(p)) p = start;
  }
  const Fisheye f(p);
  double sum = 0, mx = 0;
  int n = 0;
  for (const auto& smp : every) {
    const auto q = f.project(smp.ray, nullptr);
    if (!q) return std::nullopt;  // the fitted law does not hold the observed region
    const double e = cv::norm(*q - smp.pixel);
    sum += e * e;
    mx = std::max(mx, e);
    ++n;
  }
  fit.K = fit.exact ? cal.camera.K : f.K;  // exact: with the native skew (cv::fisheye::projectPoints' alpha)
  fit.D = {p[4], p[5], p[6], p[7]};
  fit.rms_px = std::sqrt(sum / n);
  fit.max_px = mx;
  return fit;
}

}  // namespace decal

#include "core/rig/kalibr_fit.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/calibrate/opencv_fit.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/block_arrow_lm.h"

namespace decal {
namespace {

// decal's model of a Kalibr distortion: radtan is opencv8 with k3..k6 = 0.
std::unique_ptr<DistortionModel> kalibr_distortion(const std::string& name, const std::vector<double>& coeffs) {
  if (name == "radtan") {
    std::vector<double> k(8, 0.0);
    std::copy(coeffs.begin(), coeffs.end(), k.begin());
    return make_distortion_model("opencv8", k);
  }
  return make_distortion_model("kannala-brandt", coeffs);
}

// fu fv pu pv + 4 coefficients of `law` ("radtan" | "equidistant").
struct PinholeLaw {
  cv::Matx33d K;
  std::unique_ptr<DistortionModel> model;
  PinholeLaw(const std::string& law, const Eigen::VectorXd& p) : K(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1) {
    model = kalibr_distortion(law, {p[4], p[5], p[6], p[7]});
  }
  // the pixel of ray x, with d q / d params (2x8) when J is given
  std::optional<cv::Point2d> project(const cv::Point2d& x, Eigen::MatrixXd* J) const {
    Matrix2Xd Jd;
    const auto m = model->distort_with_jacobians(x, nullptr, J ? &Jd : nullptr, nullptr);
    if (!m) return std::nullopt;
    if (J) {
      J->setZero(2, 8);
      (*J)(0, 0) = m->x;
      (*J)(1, 1) = m->y;
      (*J)(0, 2) = 1;
      (*J)(1, 3) = 1;
      J->row(0).tail(4) = K(0, 0) * Jd.row(0).head(4);
      J->row(1).tail(4) = K(1, 1) * Jd.row(1).head(4);
    }
    return apply_K(K, *m);
  }
};

bool admissible(const Eigen::VectorXd& p) { return p.allFinite() && p[0] > 0 && p[1] > 0; }

struct LawFit {
  Eigen::VectorXd p;
  double rms = HUGE_VAL, max = HUGE_VAL;
};

std::optional<LawFit> fit_law(const std::string& law, const Calibration& cal, const std::vector<FitSample>& fit_on,
                              const std::vector<FitSample>& every) {
  Eigen::VectorXd p(8);
  p << cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2), cal.camera.K(1, 2), 0, 0, 0, 0;
  {  // linear start: the coefficients for decal's fx fy cx cy
    Eigen::MatrixXd A(2 * fit_on.size(), 4);
    Eigen::VectorXd b(2 * fit_on.size());
    const PinholeLaw f0(law, p);
    int rows = 0;
    for (const auto& s : fit_on) {
      Eigen::MatrixXd J;
      const auto q = f0.project(s.ray, &J);
      if (!q) continue;
      A.middleRows(rows, 2) = J.rightCols(4);
      b.segment(rows, 2) << s.pixel.x - q->x, s.pixel.y - q->y;
      rows += 2;
    }
    if (rows < 8) return std::nullopt;
    const Eigen::VectorXd dk = A.topRows(rows).colPivHouseholderQr().solve(b.head(rows));
    if (dk.allFinite()) p.tail(4) = dk;
  }
  BlockArrowProblem prob;
  prob.n_shared = 8;
  prob.block_sizes.assign(fit_on.size(), 0);
  prob.residuals = [&](int i, const Eigen::VectorXd& c, const Eigen::VectorXd&, Eigen::VectorXd& r, Eigen::MatrixXd* J,
                       Eigen::MatrixXd*) {
    if (!admissible(c)) return false;
    const auto q = PinholeLaw(law, c).project(fit_on[i].ray, J);
    if (!q) return false;
    r.resize(2);
    r << q->x - fit_on[i].pixel.x, q->y - fit_on[i].pixel.y;
    return true;
  };
  prob.admissible = admissible;
  LmSettings lm;
  lm.relative_tolerance = 1e-12;
  lm.damping = LmSettings::Damping::MarquardtFloor;
  std::vector<Eigen::VectorXd> none(fit_on.size());
  double cost = 0;
  if (block_arrow_cost(prob, p, none, cost, nullptr, nullptr)) solve_block_arrow(prob, p, none, lm, &cost);
  if (!admissible(p)) return std::nullopt;
  const PinholeLaw f(law, p);
  LawFit out{p, 0, 0};
  double sse = 0;
  for (const auto& s : every) {
    const auto q = f.project(s.ray, nullptr);
    if (!q) return std::nullopt;  // the law does not hold the observed region
    const double e = cv::norm(*q - s.pixel);
    sse += e * e;
    out.max = std::max(out.max, e);
  }
  out.rms = std::sqrt(sse / every.size());
  return out;
}

std::vector<double> fxfycxcy(const cv::Matx33d& K) { return {K(0, 0), K(1, 1), K(0, 2), K(1, 2)}; }

}  // namespace

std::optional<KalibrCamera> exact_kalibr_camera(const Calibration& cal, std::string* why) {
  const auto fail = [&](const std::string& text) -> std::optional<KalibrCamera> {
    if (why) *why = text;
    return std::nullopt;
  };
  if (cal.camera.K(0, 1) != 0.0) return fail("K has a skew, which no Kalibr model holds");
  KalibrCamera k;
  k.exact = true;
  k.camera_model = "pinhole";
  k.intrinsics = fxfycxcy(cal.camera.K);
  if (!cal.camera.distortion) {
    k.distortion_model = "radtan";
    k.distortion_coeffs = {0, 0, 0, 0};
    return k;
  }
  const DistortionModel& d = *cal.camera.distortion;
  if (const auto D = d.fisheye_equivalent()) {
    k.distortion_model = "equidistant";
    k.distortion_coeffs = *D;
    return k;
  }
  if (d.name() == "double-sphere" || d.name() == "eucm") {
    const std::vector<double> p = d.params();
    k.camera_model = d.name() == "eucm" ? "eucm" : "ds";
    k.intrinsics = {p[0], p[1], cal.camera.K(0, 0), cal.camera.K(1, 1), cal.camera.K(0, 2), cal.camera.K(1, 2)};
    k.distortion_model = "none";
    return k;
  }
  if (const auto c = d.opencv8_equivalent()) {
    if ((*c)[4] != 0 || (*c)[5] != 0 || (*c)[6] != 0 || (*c)[7] != 0)
      return fail("its OpenCV k3..k6 are not 0, which Kalibr's radtan (k1 k2 p1 p2) has not");
    k.distortion_model = "radtan";
    k.distortion_coeffs = {(*c)[0], (*c)[1], (*c)[2], (*c)[3]};
    return k;
  }
  return fail("decal's " + d.name() + " model (" + to_string(d.domain()) + " coordinates) is none of Kalibr's");
}

KalibrCamera kalibr_camera(const Calibration& cal, const Observations& obs) {
  std::string why;
  if (auto exact = exact_kalibr_camera(cal, &why)) return *exact;
  const auto every = opencv_fit_samples(cal, obs);
  if (every.empty()) throw NumericalError("Kalibr export: " + why + ", and no observed corner to fit a Kalibr model over");
  const auto fit_on = opencv_fit_samples(cal, obs, 2);
  std::optional<LawFit> best;
  std::string best_law;
  for (const char* law : {"radtan", "equidistant"}) {
    const auto f = fit_law(law, cal, fit_on, every);
    if (f && (!best || f->rms < best->rms)) best = f, best_law = law;
  }
  if (!best) throw NumericalError("Kalibr export: " + why + ", and neither radtan nor equidistant fits the observed region");
  KalibrCamera k;
  k.camera_model = "pinhole";
  k.intrinsics = {best->p[0], best->p[1], best->p[2], best->p[3]};
  k.distortion_model = best_law;
  k.distortion_coeffs = {best->p[4], best->p[5], best->p[6], best->p[7]};
  k.fit_rms_px = best->rms;
  k.fit_max_px = best->max;
  k.fit_samples = static_cast<int>(every.size());
  k.why_fitted = why;
  return k;
}

std::optional<cv::Point2d> kalibr_project(const KalibrCamera& cam, const cv::Vec3d& X) {
  const std::vector<double>& p = cam.intrinsics;
  if (cam.camera_model == "pinhole") {
    if (!(X[2] > 0)) return std::nullopt;
    const auto m = kalibr_distortion(cam.distortion_model, cam.distortion_coeffs)->distort({X[0] / X[2], X[1] / X[2]});
    if (!m) return std::nullopt;
    return cv::Point2d(p[0] * m->x + p[2], p[1] * m->y + p[3]);
  }
  const auto model = make_distortion_model(cam.camera_model == "ds" ? "double-sphere" : "eucm", {p[0], p[1]});
  const auto m = model->project_ray(X);
  if (!m) return std::nullopt;
  return cv::Point2d(p[2] * m->x + p[4], p[3] * m->y + p[5]);
}

}  // namespace decal

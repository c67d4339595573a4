// Projection uncertainty (header comment). The Jacobian of the final reprojection residuals is
// built here by central differences rather than taken from the optimiser: it is evaluated once
// per calibration, and so it does not depend on the optimiser's internals.
#include "core/calibrate/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibrate/options.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/scaled_inverse.h"

namespace decal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTargetMovePx = 1e-3;  // finite-difference steps move the corners by about this

enum class Kind { Fx, Fy, Cx, Cy, Skew, Dist, CentreX, CentreY };
struct Param {
  Kind kind;
  int index = 0;  // into the model's params() for Dist
};

std::vector<Param> free_parameters(const Calibration& cal, const RefinedParameters& r) {
  std::vector<Param> p = {{Kind::Fx}, {Kind::Fy}, {Kind::Cx}, {Kind::Cy}};
  if (r.skew) p.push_back({Kind::Skew});
  if (cal.camera.distortion) {
    if (r.distortion)
      for (int k = 0; k < static_cast<int>(cal.camera.distortion->params().size()); ++k) p.push_back({Kind::Dist, k});
    if (r.centre && cal.camera.distortion->has_centre()) {
      p.push_back({Kind::CentreX});
      p.push_back({Kind::CentreY});
    }
  }
  return p;
}

double value_of(const Calibration& c, const Param& p) {
  switch (p.kind) {
    case Kind::Fx: return c.camera.K(0, 0);
    case Kind::Fy: return c.camera.K(1, 1);
    case Kind::Cx: return c.camera.K(0, 2);
    case Kind::Cy: return c.camera.K(1, 2);
    case Kind::Skew: return c.camera.K(0, 1);
    case Kind::Dist: return c.camera.distortion->params()[p.index];
    case Kind::CentreX: return c.camera.distortion->centre().x;
    case Kind::CentreY: return c.camera.distortion->centre().y;
  }
  return 0;
}

// A copy of `cal` (with its own model) whose parameter p is moved by delta.
Calibration moved(const Calibration& cal, const Param& p, double delta) {
  Calibration c;
  c.camera.K = cal.camera.K;
  c.board_warp = cal.board_warp;
  if (cal.camera.distortion) c.camera.distortion = std::shared_ptr<DistortionModel>(cal.camera.distortion->clone());
  switch (p.kind) {
    case Kind::Fx: c.camera.K(0, 0) += delta; break;
    case Kind::Fy: c.camera.K(1, 1) += delta; break;
    case Kind::Cx: c.camera.K(0, 2) += delta; break;
    case Kind::Cy: c.camera.K(1, 2) += delta; break;
    case Kind::Skew: c.camera.K(0, 1) += delta; break;
    case Kind::Dist: {
      std::vector<double> v = c.camera.distortion->params();
      v[p.index] += delta;
      c.camera.distortion->set_params(v);
      break;
    }
    case Kind::CentreX: c.camera.distortion->set_centre(c.camera.distortion->centre() + cv::Point2d(delta, 0)); break;
    case Kind::CentreY: c.camera.distortion->set_centre(c.camera.distortion->centre() + cv::Point2d(0, delta)); break;
  }
  return c;
}

// A used corner: its view, camera-frame point and weight.
struct Corner {
  int view;
  cv::Point2d detected;
  cv::Point3d X;   // R P_bowed + t
  cv::Point3d RP;  // R P_bowed
  cv::Vec3d Rz;    // R e_z: d X / d (bow height)
  cv::Vec2d bow;   // d height / d (kx, ky)
  double w;
};

// Projections of every corner's camera-frame point through c; false when one does not project.
bool project_all(const Calibration& c, const std::vector<Corner>& corners, std::vector<cv::Point2d>& out) {
  out.resize(corners.size());
  for (size_t k = 0; k < corners.size(); ++k) {
    const auto q = c.project(corners[k].X);
    if (!q) return false;
    out[k] = *q;
  }
  return true;
}

// d q / d X (2x3) at X through c, by central differences.
Eigen::Matrix<double, 2, 3> d_q_d_point(const Calibration& c, const cv::Point3d& X) {
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6 * cv::norm(X);
  for (int k = 0; k < 3; ++k) {
    cv::Point3d d(k == 0 ? h : 0, k == 1 ? h : 0, k == 2 ? h : 0);
    const auto a = c.project(X + d), b = c.project(X - d);
    if (!a || !b) throw NumericalError("projection uncertainty: a point does not project near the solution");
    J(0, k) = (a->x - b->x) / (2 * h);
    J(1, k) = (a->y - b->y) / (2 * h);
  }
  return J;
}

Eigen::Matrix3d skew_of(const cv::Point3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z, v.y, v.z, 0, -v.x, -v.y, v.x, 0;
  return S;
}

cv::Matx22d to_matx(const Eigen::Matrix2d& m) { return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)}; }

}  // namespace

RefinedParameters parameters_refined(const Calibration& cal, const CalibrateOptions& options) {
  RefinedParameters r;
  r.board_warp = cal.board_warp_refined;
  if (method_from_string(options.method) == Method::Zhang) {
    r.skew = true;  // Zhang's LM refines the skew and every coefficient; its models have no centre
    return r;
  }
  const ModelInfo& info = model_info(chosen_model(options));
  r.distortion = info.refine_jointly;
  r.centre = info.refine_jointly && info.fit_centre;
  return r;
}

double worst_direction_sigma(const cv::Matx22d& c) {
  const double m = 0.5 * (c(0, 0) + c(1, 1)), d = 0.5 * (c(0, 0) - c(1, 1));
  return std::sqrt(std::max(0.0, m + std::sqrt(d * d + c(0, 1) * c(1, 0))));
}

ProjectionCovariances projection_covariances(const Calibration& cal, const Board& board, const Observations& obs,
                                             const RefinedParameters& refined, const std::vector<cv::Point2d>& pixels) {
  const int n_views = static_cast<int>(obs.views.size());
  if (static_cast<int>(cal.poses.size()) != n_views)
    throw NumericalError("projection uncertainty: the calibration has no pose per view");
  // The used corners.
  std::vector<Corner> corners;
  for (int v = 0; v < n_views; ++v) {
    cv::Matx33d R;
    cv::Rodrigues(cal.poses[v].rvec, R);
    const cv::Vec3d Rz(R(0, 2), R(1, 2), R(2, 2));
    for (int j = 0; j < board.size(); ++j) {
      const double w = cal.used_weights.size() == obs.views.size() ? cal.used_weights[v][j] : obs.views[v].weights[j];
      if (!(w > 0)) continue;
      const cv::Point3d P = cal.board_warp.apply(board.points[j]);
      const cv::Vec3d RP = R * cv::Vec3d(P.x, P.y, P.z);
      const cv::Vec3d X = RP + cal.poses[v].tvec;
      corners.push_back({v, obs.views[v].points[j], {X[0], X[1], X[2]}, {RP[0], RP[1], RP[2]}, Rz,
                         cal.board_warp.basis(board.points[j]), w});
    }
  }
  std::vector<cv::Point2d> q0;
  if (!project_all(cal, corners, q0)) throw NumericalError("projection uncertainty: a used corner does not project");

  // d q / d intrinsics by central differences, each step scaled to move the corners ~1e-3 px.
  const std::vector<Param> params = free_parameters(cal, refined);
  const int m = static_cast<int>(params.size()), mw = m + (refined.board_warp ? 2 : 0);
  const int n = static_cast<int>(corners.size());
  Eigen::MatrixXd Ja(2 * n, mw);
  Ja.setZero();
  std::vector<std::pair<Calibration, Calibration>> pm;  // the +h and -h copies, for the query rays
  std::vector<double> steps;
  std::vector<cv::Point2d> qa, qb;
  for (int k = 0; k < m; ++k) {
    const double x = value_of(cal, params[k]);
    double h = x != 0 ? 1e-6 * std::abs(x) : 1e-6;
    double move = 0;
    for (int tries = 0; tries < 8 && !(move > 0); ++tries, h /= 100) {
      if (!project_all(moved(cal, params[k], h), corners, qa)) continue;
      move = 0;
      for (int c = 0; c < n; ++c) move = std::max(move, cv::norm(qa[c] - q0[c]));
      if (move > 0) break;
    }
    if (!(move > 0)) throw NumericalError("projection uncertainty: a camera parameter does not move the corners");
    h *= kTargetMovePx / move;
    pm.emplace_back(moved(cal, params[k], h), moved(cal, params[k], -h));
    steps.push_back(h);
    if (!project_all(pm.back().first, corners, qa) || !project_all(pm.back().second, corners, qb))
      throw NumericalError("projection uncertainty: a corner does not project near the solution");
    for (int c = 0; c < n; ++c) {
      Ja(2 * c, k) = (qa[c].x - qb[c].x) / (2 * h);
      Ja(2 * c + 1, k) = (qa[c].y - qb[c].y) / (2 * h);
    }
  }

  // Normal equations, block-arrow: U (intrinsics + bow), V_i (pose i), W_i (cross terms).
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(mw, mw);
  std::vector<Eigen::Matrix<double, 6, 6>> V(n_views, Eigen::Matrix<double, 6, 6>::Zero());
  std::vector<Eigen::MatrixXd> W(n_views, Eigen::MatrixXd::Zero(mw, 6));
  double cost = 0;
  for (int c = 0; c < n; ++c) {
    const Corner& k = corners[c];
    const double s = std::sqrt(k.w);
    const Eigen::Matrix<double, 2, 3> JX = d_q_d_point(cal, k.X);
    Eigen::MatrixXd A = Ja.middleRows(2 * c, 2);
    if (refined.board_warp) {
      const Eigen::Vector2d dz = JX * Eigen::Vector3d(k.Rz[0], k.Rz[1], k.Rz[2]);
      A.col(m) = dz * k.bow[0];
      A.col(m + 1) = dz * k.bow[1];
    }
    A *= s;
    Eigen::Matrix<double, 2, 6> B;
    B.leftCols(3) = -JX * skew_of(k.RP);  // X = exp([omega]x) R P + t + delta t
    B.rightCols(3) = JX;
    B *= s;
    U += A.transpose() * A;
    V[k.view] += B.transpose() * B;
    W[k.view] += A.transpose() * B;
    const cv::Point2d e = k.detected - q0[c];
    cost += k.w * e.dot(e);
  }
  const int n_res = 2 * n, n_par = mw + 6 * n_views;
  if (n_res <= n_par) throw NumericalError("projection uncertainty: fewer residuals than parameters");
  const double sigma2 = cost / (n_res - n_par);

  // Schur complement on (intrinsics, bow); G = sum_i W_i V_i^-1 M_i^T, M_i = [I 0] / n_views picks
  // the mean rotation rho of the poses' updates.
  Eigen::MatrixXd S = U, G = Eigen::MatrixXd::Zero(mw, 3);
  Eigen::Matrix3d Mrr = Eigen::Matrix3d::Zero();
  for (int v = 0; v < n_views; ++v) {
    Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(V[v]);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0))
      throw NumericalError("projection uncertainty: a view's pose is not determined");
    const Eigen::Matrix<double, 6, 6> Vi = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
    S -= W[v] * Vi * W[v].transpose();
    G += W[v] * Vi.leftCols(3) / n_views;
    Mrr += Vi.topLeftCorner(3, 3) / (double(n_views) * n_views);
  }
  // Invert S with its diagonal scaled to 1 (the parameters' units differ by many decades).
  const ScaledInverse si = scaled_pseudo_inverse(S, 1e-12);
  if (si.dropped > 0) throw NumericalError("projection uncertainty: the normal equations are singular");
  const Eigen::MatrixXd& Sinv = si.inverse;
  // Covariance of (a, bow, rho).
  Eigen::MatrixXd C(mw + 3, mw + 3);
  C.topLeftCorner(mw, mw) = Sinv;
  C.topRightCorner(mw, 3) = -Sinv * G;
  C.bottomLeftCorner(3, mw) = C.topRightCorner(mw, 3).transpose();
  C.bottomRightCorner(3, 3) = Mrr + G.transpose() * Sinv * G;
  C *= sigma2;

  ProjectionCovariances out;
  out.noise_px = std::sqrt(sigma2);
  const cv::Matx22d nan2(kNaN, kNaN, kNaN, kNaN);
  for (const cv::Point2d& pixel : pixels) {
    const auto v = cal.unproject_ray(pixel);
    if (!v) {
      out.fixed_ray.push_back(nan2);
      out.implied_rotation.push_back(nan2);
      continue;
    }
    // in front: the point (X/Z, Y/Z, 1) of the ray; at or past 90 degrees the unit ray
    const double scale = (*v)[2] > 0 ? 1.0 / (*v)[2] : 1.0;
    const cv::Point3d ray((*v)[0] * scale, (*v)[1] * scale, (*v)[2] * scale);
    Eigen::MatrixXd Jq = Eigen::MatrixXd::Zero(2, mw + 3);
    bool ok = true;
    for (int k = 0; k < m && ok; ++k) {
      const auto a = pm[k].first.project(ray), b = pm[k].second.project(ray);
      ok = a && b;
      if (ok) Jq.col(k) << (a->x - b->x) / (2 * steps[k]), (a->y - b->y) / (2 * steps[k]);
    }
    if (!ok) {
      out.fixed_ray.push_back(nan2);
      out.implied_rotation.push_back(nan2);
      continue;
    }
    Jq.rightCols(3) = -d_q_d_point(cal, ray) * skew_of(ray);  // d q / d rho: the ray turns by rho x v
    const Eigen::MatrixXd Jf = Jq.leftCols(mw);
    out.fixed_ray.push_back(to_matx(Jf * C.topLeftCorner(mw, mw) * Jf.transpose()));
    out.implied_rotation.push_back(to_matx(Jq * C * Jq.transpose()));
  }
  return out;
}

void fill_projection_uncertainty(Calibration& cal, const Board& board, const Observations& obs,
                                 const CalibrateOptions& options) {
  const int W = cal.camera.image_width, H = cal.camera.image_height;
  Calibration::UncertaintyMap map;
  map.nx = 30;
  map.ny = std::max(2, static_cast<int>(std::lround(double(H) / W * map.nx)));
  std::vector<cv::Point2d> pixels;
  for (int j = 0; j < map.ny; ++j)
    for (int i = 0; i < map.nx; ++i) pixels.emplace_back(i * (W - 1.0) / (map.nx - 1), j * (H - 1.0) / (map.ny - 1));
  pixels.push_back(image_centre(cv::Size(W, H)));
  ProjectionCovariances pc;
  try {
    pc = projection_covariances(cal, board, obs, parameters_refined(cal, options), pixels);
  } catch (const NumericalError& e) {
    cal.warnings.push_back(std::string("no projection uncertainty: ") + e.what());
    return;
  }
  map.noise_px = pc.noise_px;
  for (int k = 0; k < map.nx * map.ny; ++k) map.sigma_px.push_back(worst_direction_sigma(pc.implied_rotation[k]));
  const double at_centre = worst_direction_sigma(pc.implied_rotation.back());

  // Median and max over the grid points inside the convex hull of the used corners.
  std::vector<cv::Point2f> used, hull;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int j = 0; j < board.size(); ++j)
      if ((cal.used_weights.size() == obs.views.size() ? cal.used_weights[v][j] : obs.views[v].weights[j]) > 0)
        used.emplace_back(static_cast<float>(obs.views[v].points[j].x), static_cast<float>(obs.views[v].points[j].y));
  if (used.size() >= 3) cv::convexHull(used, hull);
  std::vector<double> inside;
  for (int k = 0; k < map.nx * map.ny; ++k)
    if (std::isfinite(map.sigma_px[k]) && hull.size() >= 3 &&
        cv::pointPolygonTest(hull, cv::Point2f(float(pixels[k].x), float(pixels[k].y)), false) >= 0)
      inside.push_back(map.sigma_px[k]);
  if (inside.empty()) inside.push_back(at_centre);
  std::sort(inside.begin(), inside.end());
  const size_t h = inside.size() / 2;
  const double median = inside.size() % 2 ? inside[h] : 0.5 * (inside[h - 1] + inside[h]);

  // The valid-intrinsics region: the largest outer contour of the cells below the noise.
  cv::Mat mask(map.ny, map.nx, CV_8UC1);
  for (int k = 0; k < map.nx * map.ny; ++k) mask.at<uchar>(k / map.nx, k % map.nx) = map.sigma_px[k] < map.noise_px;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (!contours.empty()) {
    const auto best = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
      return cv::contourArea(a) < cv::contourArea(b);
    });
    std::vector<cv::Point2d> region;
    for (const cv::Point& p : *best)
      region.emplace_back(std::round(p.x * (W - 1.0) / (map.nx - 1)), std::round(p.y * (H - 1.0) / (map.ny - 1)));
    region.push_back(region.front());
    if (region.size() >= 4) map.valid_region = region;
  }
  cal.projection_uncertainty_px = cv::Vec3d(at_centre, median, inside.back());
  cal.uncertainty_map = std::move(map);
}

}  // namespace decal

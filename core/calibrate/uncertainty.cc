// Projection uncertainty (header comment). The Jacobian of the final reprojection residuals is
// built here from Camera::project's analytic Jacobians rather than taken from the optimiser, so
// that it does not depend on the optimiser's internals; no difference quotient reaches across
// the model's domain edge.
#include "core/calibrate/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibrate/options.h"
#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/scaled_inverse.h"

namespace decal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// The column of Camera::project's d_pixel_d_params that holds parameter p.
int camera_column(const Calibration& cal, const Param& p) {
  const int n = cal.camera.distortion ? static_cast<int>(cal.camera.distortion->params().size()) : 0;
  switch (p.kind) {
    case Kind::Fx: return 0;
    case Kind::Fy: return 1;
    case Kind::Cx: return 2;
    case Kind::Cy: return 3;
    case Kind::Skew: return 4;
    case Kind::Dist: return 5 + p.index;
    case Kind::CentreX: return 5 + n;
    case Kind::CentreY: return 6 + n;
  }
  return 0;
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

// The projection of X through the calibration with d q / d X (2x3) and d q / d (free
// parameters) (2 x m, the columns of `params`); nullopt outside the model's domain.
struct Projected {
  cv::Point2d q;
  Eigen::Matrix<double, 2, 3> d_q_d_X;
  Eigen::MatrixXd d_q_d_a;
};
std::optional<Projected> project_with_jacobians(const Calibration& cal, const cv::Point3d& X,
                                                const std::vector<Param>& params) {
  Projected out;
  CameraParamsJacobian J;
  const auto q = cal.camera.project(Eigen::Vector3d(X.x, X.y, X.z), &out.d_q_d_X, &J);
  if (!q || !out.d_q_d_X.allFinite() || !J.allFinite()) return std::nullopt;
  out.q = *q;
  out.d_q_d_a.resize(2, static_cast<Eigen::Index>(params.size()));
  for (size_t k = 0; k < params.size(); ++k) out.d_q_d_a.col(Eigen::Index(k)) = J.col(camera_column(cal, params[k]));
  return out;
}

Eigen::Matrix3d skew_of(const cv::Point3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z, v.y, v.z, 0, -v.x, -v.y, v.x, 0;
  return S;
}

cv::Matx22d to_matx(const Eigen::Matrix2d& m) { return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)}; }

// The used corners (weight > 0 in the calibration, else in `obs`), on the bowed board.
std::vector<Corner> used_corners(const Calibration& cal, const Board& board, const Observations& obs) {
  const int n_views = static_cast<int>(obs.views.size());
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
  return corners;
}

// Normal equations, block-arrow: U (intrinsics + bow), V_i (pose i), W_i (cross terms);
// and the cost at the solution.
struct NormalEquations {
  Eigen::MatrixXd U;
  std::vector<Eigen::Matrix<double, 6, 6>> V;
  std::vector<Eigen::MatrixXd> W;
  double cost = 0;
};

NormalEquations normal_equations(const Calibration& cal, const std::vector<Corner>& corners,
                                 const std::vector<Param>& params, int mw, bool board_warp, int n_views) {
  const int m = static_cast<int>(params.size());
  NormalEquations ne;
  ne.U = Eigen::MatrixXd::Zero(mw, mw);
  ne.V.assign(n_views, Eigen::Matrix<double, 6, 6>::Zero());
  ne.W.assign(n_views, Eigen::MatrixXd::Zero(mw, 6));
  for (const Corner& k : corners) {
    const auto p = project_with_jacobians(cal, k.X, params);
    if (!p) throw NumericalError("projection uncertainty: a used corner does not project");
    const double s = std::sqrt(k.w);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, mw);
    A.leftCols(m) = p->d_q_d_a;
    if (board_warp) {
      const Eigen::Vector2d dz = p->d_q_d_X * Eigen::Vector3d(k.Rz[0], k.Rz[1], k.Rz[2]);
      A.col(m) = dz * k.bow[0];
      A.col(m + 1) = dz * k.bow[1];
    }
    A *= s;
    Eigen::Matrix<double, 2, 6> B;
    B.leftCols(3) = -p->d_q_d_X * skew_of(k.RP);  // X = exp([omega]x) R P + t + delta t
    B.rightCols(3) = p->d_q_d_X;
    B *= s;
    ne.U += A.transpose() * A;
    ne.V[k.view] += B.transpose() * B;
    ne.W[k.view] += A.transpose() * B;
    const cv::Point2d e = k.detected - p->q;
    ne.cost += k.w * e.dot(e);
  }
  return ne;
}

// Covariance of (a, bow, rho) from the normal equations: the Schur complement on
// (intrinsics, bow); G = sum_i W_i V_i^-1 M_i^T, M_i = [I 0] / n_views picks the mean
// rotation rho of the poses' updates.
Eigen::MatrixXd parameter_covariance(const NormalEquations& ne, int mw, int n_views, double sigma2) {
  const Eigen::MatrixXd& U = ne.U;
  const std::vector<Eigen::Matrix<double, 6, 6>>& V = ne.V;
  const std::vector<Eigen::MatrixXd>& W = ne.W;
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
  // Invert S with its diagonal scaled to 1 (the parameters' units differ by many decades). A
  // direction below 1e-12 of the largest eigenvalue moves no corner (OpenCV's rational numerator
  // and denominator trading off): the pseudo-inverse holds it, so the rays' spread is the one the
  // corners determine.
  const ScaledInverse si = scaled_pseudo_inverse(S, 1e-12);
  const Eigen::MatrixXd& Sinv = si.inverse;
  // Covariance of (a, bow, rho).
  Eigen::MatrixXd C(mw + 3, mw + 3);
  C.topLeftCorner(mw, mw) = Sinv;
  C.topRightCorner(mw, 3) = -Sinv * G;
  C.bottomLeftCorner(3, mw) = C.topRightCorner(mw, 3).transpose();
  C.bottomRightCorner(3, 3) = Mrr + G.transpose() * Sinv * G;
  C *= sigma2;
  return C;
}

// The covariances of the projections of `pixels`' rays: with the ray fixed, and through the
// implied rotation (C over (a, bow, rho)). NaN where a pixel has no ray or its ray no projection.
ProjectionCovariances propagate_to_rays(const Calibration& cal, const std::vector<Param>& params,
                                        const Eigen::MatrixXd& C, int mw, double sigma2,
                                        const std::vector<cv::Point2d>& pixels) {
  const int m = static_cast<int>(params.size());
  ProjectionCovariances out;
  out.noise_px = std::sqrt(sigma2);
  const cv::Matx22d nan2(kNaN, kNaN, kNaN, kNaN);
  for (const cv::Point2d& pixel : pixels) {
    const auto v = cal.unproject_ray(pixel);
    const auto p = v ? project_with_jacobians(cal, cv::Point3d((*v)[0], (*v)[1], (*v)[2]), params) : std::nullopt;
    if (!p) {
      out.fixed_ray.push_back(nan2);
      out.implied_rotation.push_back(nan2);
      continue;
    }
    const cv::Point3d ray((*v)[0], (*v)[1], (*v)[2]);
    Eigen::MatrixXd Jq = Eigen::MatrixXd::Zero(2, mw + 3);
    Jq.leftCols(m) = p->d_q_d_a;
    Jq.rightCols(3) = -p->d_q_d_X * skew_of(ray);  // d q / d rho: the ray turns by rho x v
    const Eigen::MatrixXd Jf = Jq.leftCols(mw);
    out.fixed_ray.push_back(to_matx(Jf * C.topLeftCorner(mw, mw) * Jf.transpose()));
    out.implied_rotation.push_back(to_matx(Jq * C * Jq.transpose()));
  }
  return out;
}

}  // namespace

RefinedParameters parameters_refined(const Calibration& cal, const CalibrateOptions& options) {
  RefinedParameters r;
  r.board_warp = cal.board_warp_refined;
  if (method_from_string(options.method) == Method::Zhang) {
    r.skew = true;  // Zhang's LM refines the skew and every coefficient; its models have no centre
    return r;
  }
  const MethodPolicy& policy = method_policy(chosen_model(options));
  r.distortion = policy.refine_jointly;
  r.centre = policy.refine_jointly && policy.fit_centre;
  return r;
}

double worst_direction_sigma(const cv::Matx22d& c) {
  if (!(std::isfinite(c(0, 0)) && std::isfinite(c(0, 1)) && std::isfinite(c(1, 0)) && std::isfinite(c(1, 1))))
    return kNaN;  // no projection there (std::max below would turn NaN into 0)
  const double m = 0.5 * (c(0, 0) + c(1, 1)), d = 0.5 * (c(0, 0) - c(1, 1));
  return std::sqrt(std::max(0.0, m + std::sqrt(d * d + c(0, 1) * c(1, 0))));
}

ProjectionCovariances projection_covariances(const Calibration& cal, const Board& board, const Observations& obs,
                                             const RefinedParameters& refined, const std::vector<cv::Point2d>& pixels) {
  const int n_views = static_cast<int>(obs.views.size());
  if (static_cast<int>(cal.poses.size()) != n_views)
    throw NumericalError("projection uncertainty: the calibration has no pose per view");
  const std::vector<Corner> corners = used_corners(cal, board, obs);
  const std::vector<Param> params = free_parameters(cal, refined);
  const int mw = static_cast<int>(params.size()) + (refined.board_warp ? 2 : 0);
  const int n = static_cast<int>(corners.size());
  const NormalEquations ne = normal_equations(cal, corners, params, mw, refined.board_warp, n_views);
  const int n_res = 2 * n, n_par = mw + 6 * n_views;
  if (n_res <= n_par) throw NumericalError("projection uncertainty: fewer residuals than parameters");
  const double sigma2 = ne.cost / (n_res - n_par);
  const Eigen::MatrixXd C = parameter_covariance(ne, mw, n_views, sigma2);
  return propagate_to_rays(cal, params, C, mw, sigma2, pixels);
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

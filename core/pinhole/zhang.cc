#include "core/pinhole/zhang.h"

#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

namespace {

// Zhang eq. 8: h_i^T B h_j = v_ij^T b, b = (B11 B12 B22 B13 B23 B33).
Eigen::Matrix<double, 6, 1> v_ij(const cv::Matx33d& H, int i, int j) {
  Eigen::Matrix<double, 6, 1> v;
  v << H(0, i) * H(0, j), H(0, i) * H(1, j) + H(1, i) * H(0, j), H(1, i) * H(1, j),
      H(2, i) * H(0, j) + H(0, i) * H(2, j), H(2, i) * H(1, j) + H(1, i) * H(2, j), H(2, i) * H(2, j);
  return v;
}

// Similarity moving the centroid of all present corners to 0 and their RMS radius to sqrt 2.
cv::Matx33d normalising_similarity(const Observations& obs) {
  double sx = 0, sy = 0;
  long n = 0;
  for (const auto& v : obs.views)
    for (size_t i = 0; i < v.points.size(); ++i)
      if (v.present(static_cast<int>(i))) sx += v.points[i].x, sy += v.points[i].y, ++n;
  if (n == 0) return cv::Matx33d::eye();
  const double cx = sx / n, cy = sy / n;
  double d2 = 0;
  for (const auto& v : obs.views)
    for (size_t i = 0; i < v.points.size(); ++i)
      if (v.present(static_cast<int>(i))) d2 += std::pow(v.points[i].x - cx, 2) + std::pow(v.points[i].y - cy, 2);
  const double rms = std::sqrt(d2 / n);
  const double s = rms > 0 ? std::sqrt(2.0) / rms : 1.0;
  return cv::Matx33d(s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1);
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Orientation classes of the views from their vanishing lines (K-independent): views whose
// boards are parallel have the same vanishing line; a board parallel to the image plane has
// its vanishing line at infinity, l = (0, 0, 1). In the normalised frame a tilt theta moves
// the line by ~ tan(theta) / f_T, so kParallelTolerance = 0.003 is ~1.3 degrees at
// f = 800 px on a 640 px imager (less for wider lenses, more for longer ones, matching how
// the closed form's sensitivity scales).
constexpr double kParallelTolerance = 0.003;

struct OrientationClasses {
  std::vector<std::string> fronto;               // parallel to the image plane
  std::vector<std::vector<std::string>> groups;  // >= 2 views with parallel boards
  int distinct = 0;                              // number of distinct orientations
};

OrientationClasses orientation_classes(const Observations& obs, const std::vector<cv::Vec3d>& lines) {
  OrientationClasses c;
  std::vector<bool> used(lines.size(), false);
  for (size_t i = 0; i < lines.size(); ++i)
    if (std::hypot(lines[i][0], lines[i][1]) < kParallelTolerance * std::abs(lines[i][2])) {
      c.fronto.push_back(obs.views[i].name);
      used[i] = true;
    }
  if (!c.fronto.empty()) ++c.distinct;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (used[i]) continue;
    std::vector<std::string> group{obs.views[i].name};
    for (size_t j = i + 1; j < lines.size(); ++j)
      if (!used[j] && cv::norm(lines[i].cross(lines[j])) < kParallelTolerance) {
        group.push_back(obs.views[j].name);
        used[j] = true;
      }
    ++c.distinct;
    if (group.size() > 1) c.groups.push_back(group);
  }
  return c;
}

// Names of the views that make the set degenerate (for the error message).
std::string describe_degeneracy(const Observations& obs, const std::vector<cv::Vec3d>& lines) {
  const OrientationClasses c = orientation_classes(obs, lines);
  std::string s;
  if (!c.fronto.empty()) s += "; parallel to the image plane: " + join_names(c.fronto);
  for (const auto& g : c.groups) s += "; parallel to each other: " + join_names(g);
  if (s.empty()) {
    std::vector<std::string> all;
    for (const auto& v : obs.views) all.push_back(v.name);
    s = "; views: " + join_names(all);
  }
  return s;
}

}  // namespace

cv::Matx33d board_homography(const Board& board, const View& view) {
  std::vector<cv::Point2d> src, dst;
  for (int i = 0; i < board.size(); ++i)
    if (view.present(i)) {
      src.emplace_back(board.points[i].x, board.points[i].y);
      dst.push_back(view.points[i]);
    }
  if (src.size() < 4)
    throw NumericalError("view " + view.name + " has " + std::to_string(src.size()) +
                         " corners; a homography needs at least 4");
  const cv::Mat H = cv::findHomography(src, dst, 0);
  if (H.empty()) throw NumericalError("view " + view.name + ": homography estimation failed (collinear corners?)");
  cv::Matx33d Hm;
  H.convertTo(cv::Mat(3, 3, CV_64F, Hm.val), CV_64F);
  return Hm;
}

cv::Vec3d vanishing_line(const cv::Matx33d& H, const cv::Matx33d& T) {
  const cv::Matx33d HT = T * H;
  cv::Vec3d l = cv::Vec3d(HT(0, 0), HT(1, 0), HT(2, 0)).cross(cv::Vec3d(HT(0, 1), HT(1, 1), HT(2, 1)));
  l /= cv::norm(l);
  if (l[2] < 0 || (l[2] == 0 && l[1] < 0)) l = -l;
  return l;
}

Pose pose_from_homography(const cv::Matx33d& K, const cv::Matx33d& H) {
  const cv::Matx33d Ki = K.inv();
  const cv::Vec3d h1(H(0, 0), H(1, 0), H(2, 0)), h2(H(0, 1), H(1, 1), H(2, 1)), h3(H(0, 2), H(1, 2), H(2, 2));
  const cv::Vec3d a1 = Ki * h1, a2 = Ki * h2, a3 = Ki * h3;
  double s = 1.0 / cv::norm(a1);
  if (a3[2] * s < 0) s = -s;  // board in front of the camera
  const cv::Vec3d r1 = s * a1, r2 = s * a2, r3 = r1.cross(r2), t = s * a3;
  cv::Matx33d Q(r1[0], r2[0], r3[0], r1[1], r2[1], r3[1], r1[2], r2[2], r3[2]);
  // Closest rotation: Q = U S V^T -> R = U diag(1, 1, det(U V^T)) V^T.
  cv::SVD svd(cv::Mat(Q), cv::SVD::FULL_UV);
  cv::Mat R = svd.u * svd.vt;
  if (cv::determinant(R) < 0) {
    cv::Mat D = cv::Mat::eye(3, 3, CV_64F);
    D.at<double>(2, 2) = -1;
    R = svd.u * D * svd.vt;
  }
  Pose p;
  cv::Rodrigues(R, p.rvec);
  p.tvec = t;
  return p;
}

ZhangInit zhang_closed_form(const Board& board, const Observations& obs) {
  const int n = static_cast<int>(obs.views.size());
  std::vector<std::string> names;
  for (const auto& v : obs.views) names.push_back(v.name);
  if (n < 3)
    throw NumericalError("need at least 3 views with distinct board orientations for the closed-form "
                         "intrinsics (with skew), got " + std::to_string(n) + (n ? ": " + join_names(names) : ""));
  ZhangInit out;
  const cv::Matx33d T = normalising_similarity(obs);
  Eigen::MatrixXd V(2 * n, 6);
  std::vector<cv::Vec3d> lines;
  for (int i = 0; i < n; ++i) {
    out.homographies.push_back(board_homography(board, obs.views[i]));
    cv::Matx33d HT = T * out.homographies.back();
    HT *= 1.0 / cv::norm(HT);
    V.row(2 * i) = v_ij(HT, 0, 1).transpose();
    V.row(2 * i + 1) = (v_ij(HT, 0, 0) - v_ij(HT, 1, 1)).transpose();
    lines.push_back(vanishing_line(out.homographies.back(), T));
  }
  const OrientationClasses classes = orientation_classes(obs, lines);
  if (classes.distinct < 3)
    throw NumericalError("degenerate views for Zhang's closed form: only " + std::to_string(classes.distinct) +
                         " distinct board orientation(s), at least 3 are needed" + describe_degeneracy(obs, lines));
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  out.conditioning = sv.size() >= 6 ? sv[4] / sv[0] : 0.0;
  if (!(out.conditioning > 1e-5))
    throw NumericalError("degenerate views for Zhang's closed form (sigma5/sigma1 of V = " +
                         std::to_string(out.conditioning) + ": fewer than 3 distinct board orientations)" +
                         describe_degeneracy(obs, lines));
  Eigen::Matrix<double, 6, 1> b = svd.matrixV().col(5);
  if (b[0] < 0) b = -b;
  const double B11 = b[0], B12 = b[1], B22 = b[2], B13 = b[3], B23 = b[4], B33 = b[5];
  const double den = B11 * B22 - B12 * B12;
  Eigen::Matrix3d B;
  B << B11, B12, B13, B12, B22, B23, B13, B23, B33;
  if (!(B11 > 0) || !(den > 0) || !(B.determinant() > 0))
    throw NumericalError("degenerate views for Zhang's closed form (the image of the absolute conic is "
                         "not positive definite)" + describe_degeneracy(obs, lines));
  const double v0 = (B12 * B13 - B11 * B23) / den;
  const double lambda = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
  if (!(lambda / B11 > 0))
    throw NumericalError("degenerate views for Zhang's closed form (negative scale)" + describe_degeneracy(obs, lines));
  const double alpha = std::sqrt(lambda / B11);
  const double beta = std::sqrt(lambda * B11 / den);
  const double gamma = -B12 * alpha * alpha * beta / lambda;
  const double u0 = gamma * v0 / beta - B13 * alpha * alpha / lambda;
  const cv::Matx33d KT(alpha, gamma, u0, 0, beta, v0, 0, 0, 1);
  out.K = T.inv() * KT;
  out.K *= 1.0 / out.K(2, 2);
  if (!(out.K(0, 0) > 0) || !(out.K(1, 1) > 0) || !std::isfinite(out.K(0, 2)) || !std::isfinite(out.K(1, 2)))
    throw NumericalError("Zhang's closed form gave a non-physical camera matrix" + describe_degeneracy(obs, lines));
  for (int i = 0; i < n; ++i) out.poses.push_back(pose_from_homography(out.K, out.homographies[i]));
  return out;
}

std::vector<double> linear_distortion_guess(const Board& board, const Observations& obs, const ZhangInit& init,
                                            const DistortionModel& model, const std::vector<int>& free) {
  auto zero = model.clone();
  std::vector<double> p(zero->params().size(), 0.0);
  zero->set_params(p);
  const DistortionModel* diff = zero.get();
  if (model.domain() != DistortionModel::Domain::Normalized)
    throw InputError("linear distortion guess: model " + model.name() + " is not a Normalized-domain differentiable model");
  const int m = static_cast<int>(free.size());
  Eigen::MatrixXd AtA = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd Atb = Eigen::VectorXd::Zero(m);
  Eigen::Matrix2d Kl;
  Kl << init.K(0, 0), init.K(0, 1), 0, init.K(1, 1);
  for (size_t v = 0; v < obs.views.size(); ++v) {
    cv::Matx33d R;
    cv::Rodrigues(init.poses[v].rvec, R);
    for (int j = 0; j < board.size(); ++j) {
      const double w = obs.views[v].weights[j];
      if (!(w > 0)) continue;
      const cv::Vec3d X = R * cv::Vec3d(board.points[j].x, board.points[j].y, board.points[j].z) + init.poses[v].tvec;
      const cv::Point2d x(X[0] / X[2], X[1] / X[2]);
      Matrix2Xd D;
      if (!diff->distort_with_jacobians(x, nullptr, &D, nullptr)) continue;
      // the model at zero parameters (the identity, or e.g. the equidistant law of a fisheye model)
      const auto x0 = zero->distort(x);
      if (!x0) continue;
      const cv::Point2d q = apply_K(init.K, *x0);
      const Eigen::Vector2d r(obs.views[v].points[j].x - q.x, obs.views[v].points[j].y - q.y);
      Eigen::MatrixXd A(2, m);
      for (int c = 0; c < m; ++c) A.col(c) = Kl * D.col(free[c]);
      AtA += w * A.transpose() * A;
      Atb += w * A.transpose() * r;
    }
  }
  const Eigen::VectorXd k = AtA.ldlt().solve(Atb);
  for (int c = 0; c < m; ++c) p[free[c]] = std::isfinite(k[c]) ? k[c] : 0.0;
  return p;
}

}  // namespace decal

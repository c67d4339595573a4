#include "core/calibrate/implied_rotation.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/solve/block_arrow_lm.h"

namespace decal {
namespace {

// 2 (1 - <a,b>) for unit a, b, computed as |a - b|^2: no cancellation for nearby rays
// (1 - <a,b> loses everything below ~1e-16, i.e. angles below ~1e-8 rad).
double squared_chord(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d d = a - b;
  return d.dot(d);
}

double huber(double x, double s) { return x <= s ? x * x : 2.0 * s * x - s * s; }

double cost_of(const cv::Matx33d& R, const std::vector<cv::Vec3d>& v0, const std::vector<cv::Vec3d>& v1,
               double s) {
  double c = 0;
  for (size_t i = 0; i < v0.size(); ++i) c += huber(squared_chord(R * v0[i], v1[i]), s);
  return c;
}

}  // namespace

cv::Matx33d closed_form_rotation(const std::vector<cv::Vec3d>& a, const std::vector<cv::Vec3d>& b) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // sum b_i a_i^T
  for (size_t i = 0; i < a.size(); ++i)
    H += Eigen::Vector3d(b[i][0], b[i][1], b[i][2]) * Eigen::Vector3d(a[i][0], a[i][1], a[i][2]).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R(r, c);
  return out;
}

RotationFit fit_implied_rotation(const std::vector<cv::Vec3d>& v0, const std::vector<cv::Vec3d>& v1,
                                 double s) {
  if (v0.size() != v1.size()) throw NumericalError("implied rotation: vector sets differ in size");
  if (v0.size() < 3) throw NumericalError("implied rotation: the focus region contained too few points (" +
                                          std::to_string(v0.size()) + ")");
  RotationFit fit;
  fit.R10 = closed_form_rotation(v0, v1);
  // Least squares over the rotation (stored as its 9 entries; local update exp([d]x) R):
  // one residual per pair, x_i reweighted as IRLS for the Huber cost, which is the F that
  // judges the steps. x_i(exp(d) R) ~= x_i - 2 d . (R v0_i x v1_i).
  auto rotation_of = [](const Eigen::VectorXd& x) {
    return cv::Matx33d(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
  };
  auto entries_of = [](const cv::Matx33d& R) { return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(R.val, 9)); };
  BlockArrowProblem p;
  p.n_shared = 3;
  p.block_sizes.assign(v0.size(), 0);
  p.residuals = [&](int i, const Eigen::VectorXd& x, const Eigen::VectorXd&, Eigen::VectorXd& r, Eigen::MatrixXd* J,
                    Eigen::MatrixXd*) {
    const cv::Vec3d a = rotation_of(x) * v0[i];
    const double chord = squared_chord(a, v1[i]);
    const double sw = std::sqrt(chord <= s ? 1.0 : s / chord);
    r.resize(1);
    r[0] = sw * chord;
    if (J) {
      const cv::Vec3d c = a.cross(v1[i]);
      J->resize(1, 3);
      *J << sw * (-2.0 * c[0]), sw * (-2.0 * c[1]), sw * (-2.0 * c[2]);
    }
    return true;
  };
  p.cost = [&](const Eigen::VectorXd& x, const std::vector<Eigen::VectorXd>&, double& c) {
    c = cost_of(rotation_of(x), v0, v1, s);
    return true;
  };
  p.shared_plus = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& d, Eigen::VectorXd& out) {
    cv::Matx33d dR;
    cv::Rodrigues(cv::Vec3d(d[0], d[1], d[2]), dR);
    out = entries_of(dR * rotation_of(x));
  };
  LmSettings lm;
  lm.max_iterations = 500;
  lm.relative_tolerance = 1e-15;
  lm.step_tolerance = 1e-15;  // absolute, in radians
  lm.damping = LmSettings::Damping::Levenberg;
  lm.damping_down = lm.damping_up = lm.damping_up_bad = 10;
  lm.max_damping = 1e12;
  lm.max_tries = std::numeric_limits<int>::max();
  Eigen::VectorXd x = entries_of(fit.R10);
  std::vector<Eigen::VectorXd> none(v0.size());
  fit.cost = cost_of(fit.R10, v0, v1, s);
  const LmReport rep = solve_block_arrow(p, x, none, lm, &fit.cost);
  fit.R10 = rotation_of(x);
  fit.cost = rep.cost_after;
  fit.iterations = rep.iterations;
  return fit;
}

}  // namespace decal

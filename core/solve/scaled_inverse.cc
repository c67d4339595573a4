#include "core/solve/scaled_inverse.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace decal {

ScaledInverse scaled_pseudo_inverse(const Eigen::MatrixXd& S, double relative_floor) {
  const Eigen::Index m = S.rows();
  Eigen::VectorXd d(m);
  for (Eigen::Index i = 0; i < m; ++i) d[i] = S(i, i) > 0 ? 1.0 / std::sqrt(S(i, i)) : 0.0;
  ScaledInverse out;
  out.null_weight = Eigen::VectorXd::Zero(m);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.asDiagonal() * S * d.asDiagonal());
  if (es.info() != Eigen::Success) {
    out.inverse = Eigen::MatrixXd::Zero(m, m);
    out.null_weight.setOnes();
    out.dropped = static_cast<int>(m);
    return out;
  }
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const Eigen::MatrixXd& V = es.eigenvectors();
  const double floor = relative_floor * std::max(0.0, lambda.maxCoeff());
  Eigen::VectorXd inv_lambda(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const bool null = !(lambda[k] > floor);
    inv_lambda[k] = null ? 0.0 : 1.0 / lambda[k];
    if (null) {
      out.null_weight += V.col(k).cwiseAbs2();
      ++out.dropped;
    }
  }
  for (Eigen::Index i = 0; i < m; ++i)
    if (d[i] == 0) out.null_weight[i] = 1.0;
  out.inverse = d.asDiagonal() * (V * inv_lambda.asDiagonal() * V.transpose()) * d.asDiagonal();
  return out;
}

}  // namespace decal

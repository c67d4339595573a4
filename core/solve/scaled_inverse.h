// The inverse of a symmetric positive semi-definite matrix for a covariance (an information
// matrix such as a Schur complement), computed on the matrix scaled to unit diagonal: camera
// parameters differ in scale by many decades (fx in px against rational coefficients), and an
// unscaled factorisation turns their round-off into negative variances.
#pragma once
#include <Eigen/Core>

namespace decal {

struct ScaledInverse {
  Eigen::MatrixXd inverse;      // the pseudo-inverse: the dropped directions left out
  Eigen::VectorXd null_weight;  // per parameter, its squared weight in the dropped directions
                                // (1 for a parameter the matrix does not constrain at all)
  int dropped = 0;              // directions with an eigenvalue <= relative_floor x the largest
};

ScaledInverse scaled_pseudo_inverse(const Eigen::MatrixXd& S, double relative_floor);

}  // namespace decal

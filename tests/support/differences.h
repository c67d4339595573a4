// Helpers shared by the tests: central differences of a vector function, and a grid of
// pixels over an image (with its corners).
#pragma once
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace decal::testing {

// J(rows x n) of f at x by central differences with step h on every coordinate.
template <class F>
Eigen::MatrixXd central_difference(F f, const Eigen::VectorXd& x, int rows, double h) {
  Eigen::MatrixXd J(rows, x.size());
  for (int k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    J.col(k) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

inline std::vector<cv::Point2d> image_grid(int w, int h, int step) {
  std::vector<cv::Point2d> g;
  for (int y = 0; y <= h - 1; y += step)
    for (int x = 0; x <= w - 1; x += step) g.emplace_back(x, y);
  g.emplace_back(w - 1.0, h - 1.0);
  g.emplace_back(0.0, h - 1.0);
  g.emplace_back(w - 1.0, 0.0);
  return g;
}

}  // namespace decal::testing

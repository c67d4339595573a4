// Synthetic board views for the "[paper]" tests: a pin-hole (homography) image of the board,
// optionally pushed through a radial stereographic mapping about the image centre
// (r_d = 2 f tan(atan(r_u / f) / 2), Ricolfe-Viala 2013 eq. 26) and Gaussian noise.
// Deterministic for a given seed.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/observations.h"

namespace decal::testing {

struct SyntheticViews {
  Observations ideal;      // K [R t] p
  Observations distorted;  // stereographic about the centre (+ noise)
};

inline SyntheticViews make_synthetic_views(const Board& board, cv::Size size, double f, int views,
                                           unsigned seed, double noise_px = 0.0,
                                           double min_tilt_deg = 15, double max_tilt_deg = 45) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const cv::Point2d c((size.width - 1) / 2.0, (size.height - 1) / 2.0);
  double bw = 0, bh = 0;  // board extent
  for (const auto& p : board.points) {
    bw = std::max(bw, p.x);
    bh = std::max(bh, p.y);
  }
  SyntheticViews out;
  out.ideal.width = out.distorted.width = board.width;
  out.ideal.height = out.distorted.height = board.height;
  const double deg = CV_PI / 180;
  for (int v = 0; v < views; ++v) {
    const double tilt = (min_tilt_deg + (max_tilt_deg - min_tilt_deg) * 0.5 * (uni(rng) + 1)) * deg;
    const double azimuth = CV_PI * uni(rng);
    cv::Vec3d rvec(tilt * std::cos(azimuth), tilt * std::sin(azimuth), 0.3 * uni(rng));
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    // board centre on the optical axis (slightly off), at the distance that fills ~the width
    const double z = f * std::max(bw, bh) / (0.9 * size.width);
    const cv::Vec3d centre_cam(0.05 * bw * uni(rng), 0.05 * bh * uni(rng), z);
    const cv::Vec3d t = centre_cam - R * cv::Vec3d(bw / 2, bh / 2, 0);
    View ideal, dist;
    ideal.name = dist.name = "view" + std::to_string(v) + ".png";
    for (const auto& p : board.points) {
      const cv::Vec3d X = R * cv::Vec3d(p.x, p.y, p.z) + t;
      const cv::Point2d u(c.x + f * X[0] / X[2], c.y + f * X[1] / X[2]);
      const cv::Point2d du = u - c;
      const double ru = std::hypot(du.x, du.y);
      const double rd = 2 * f * std::tan(std::atan(ru / f) / 2);
      cv::Point2d d = ru > 0 ? c + du * (rd / ru) : c;
      d += cv::Point2d(noise_px * gauss(rng), noise_px * gauss(rng));
      ideal.points.push_back(u);
      dist.points.push_back(d);
      ideal.weights.push_back(1.0);
      dist.weights.push_back(1.0);
    }
    out.ideal.views.push_back(ideal);
    out.distorted.views.push_back(dist);
  }
  return out;
}

}  // namespace decal::testing

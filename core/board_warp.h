// The bow of a calibration board that is not quite flat (large boards never are), modelled as
// mrcal's calobject_warp: two axis-aligned parabolas, zero on the board's outer corners and
// deepest at its centre,
//     z(x, y) = kx (1 - xn^2) + ky (1 - yn^2),   xn, yn in [-1, 1] across the corners' extent,
// a displacement along the board frame's z axis, in board units. Refined by `--board-warp`
// (core/solve/refine_lm.h); kx = ky = 0 is the flat board every other step assumes.
#pragma once
#include <algorithm>

#include <opencv2/core.hpp>

#include "core/board.h"

namespace decal {

struct BoardWarp {
  double kx = 0, ky = 0;                // board units
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // extent of the corners, for xn, yn

  static BoardWarp for_board(const Board& board) {
    BoardWarp w;
    if (board.points.empty()) return w;
    w.x0 = w.x1 = board.points[0].x;
    w.y0 = w.y1 = board.points[0].y;
    for (const auto& p : board.points) {
      w.x0 = std::min(w.x0, p.x), w.x1 = std::max(w.x1, p.x);
      w.y0 = std::min(w.y0, p.y), w.y1 = std::max(w.y1, p.y);
    }
    if (!(w.x1 > w.x0)) w.x1 = w.x0 + 1;  // a single column: no x bow to speak of
    if (!(w.y1 > w.y0)) w.y1 = w.y0 + 1;
    return w;
  }
  bool flat() const { return kx == 0 && ky == 0; }
  // (1 - xn^2, 1 - yn^2): dz/dkx, dz/dky at P
  cv::Vec2d basis(const cv::Point3d& P) const {
    const double xn = 2 * (P.x - x0) / (x1 - x0) - 1, yn = 2 * (P.y - y0) / (y1 - y0) - 1;
    return {1 - xn * xn, 1 - yn * yn};
  }
  cv::Point3d apply(const cv::Point3d& P) const {
    if (flat()) return P;
    const cv::Vec2d b = basis(P);
    return {P.x, P.y, P.z + kx * b[0] + ky * b[1]};
  }
};

}  // namespace decal

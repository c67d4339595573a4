#include "core/calibrate/projection_diff.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/types.h"
#include "core/calibrate/implied_rotation.h"

namespace decal {

ImagerGrid sample_imager(int gridn_width, std::optional<int> gridn_height, cv::Size imager) {
  if (gridn_width < 2) throw InputError("projection diff: gridn_width must be >= 2");
  ImagerGrid g;
  g.nw = gridn_width;
  // numpy: int(round(H/W*Nw)); std::nearbyint rounds halves to even like Python's round().
  g.nh = gridn_height ? *gridn_height
                      : static_cast<int>(std::nearbyint(static_cast<double>(imager.height) / imager.width * gridn_width));
  if (g.nh < 2) throw InputError("projection diff: gridn_height must be >= 2");
  g.q.reserve(static_cast<size_t>(g.nw) * g.nh);
  const double sx = (imager.width - 1.0) / (g.nw - 1), sy = (imager.height - 1.0) / (g.nh - 1);
  for (int r = 0; r < g.nh; ++r)
    for (int c = 0; c < g.nw; ++c) g.q.emplace_back(c * sx, r * sy);
  return g;
}

double DiffGrid::rotation_deg() const {
  cv::Vec3d r;
  cv::Rodrigues(R10, r);
  return cv::norm(r) * 180.0 / CV_PI;
}

DiffGrid projection_diff(const Projector& m0, const Projector& m1, const DiffOptions& o) {
  const cv::Size size = m0.imager_size();
  if (size != m1.imager_size())
    throw InputError("projection diff: the models' imager sizes differ (" + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " vs " + std::to_string(m1.imager_size().width) + "x" +
                     std::to_string(m1.imager_size().height) + ")");
  DiffGrid d;
  d.grid = sample_imager(o.gridn_width, o.gridn_height, size);
  const size_t n = d.grid.q.size();
  d.focus_center = o.focus_center ? *o.focus_center : image_centre(size);
  d.focus_radius = o.focus_radius ? *o.focus_radius : std::min(size.width, size.height) / 6.0;
  if (o.fit_cells && o.fit_cells->size() != n) throw InputError("projection diff: fit mask has the wrong size");

  std::vector<std::optional<cv::Vec3d>> v0(n);
  for (size_t i = 0; i < n; ++i) v0[i] = m0.unproject(d.grid.q[i]);

  if (!o.intrinsics_only) {
    std::vector<cv::Vec3d> a, b;
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2d off = d.grid.q[i] - d.focus_center;
      const bool in = o.fit_cells ? (*o.fit_cells)[i] : off.dot(off) < d.focus_radius * d.focus_radius;
      if (!in || !v0[i]) continue;
      const auto v1 = m1.unproject(d.grid.q[i]);
      if (!v1) continue;
      a.push_back(*v0[i]);
      b.push_back(*v1);
    }
    d.fit_cells = static_cast<int>(a.size());
    d.R10 = fit_implied_rotation(a, b).R10;
  }

  d.diff.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (!v0[i]) continue;
    const auto q1 = m1.project(d.R10 * *v0[i]);
    if (!q1) continue;
    d.diff[i] = cv::Vec2d(q1->x - d.grid.q[i].x, q1->y - d.grid.q[i].y);
  }
  return d;
}

DiffStats diff_stats(const DiffGrid& d, const std::vector<bool>* mask) {
  DiffStats s;
  double sum2 = 0;
  for (size_t i = 0; i < d.diff.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    if (!d.diff[i]) {
      ++s.missing;
      continue;
    }
    const double len = cv::norm(*d.diff[i]);
    sum2 += len * len;
    s.max = std::max(s.max, len);
    ++s.cells;
  }
  s.rms = s.cells ? std::sqrt(sum2 / s.cells) : NAN;
  if (!s.cells) s.max = NAN;
  return s;
}

}  // namespace decal

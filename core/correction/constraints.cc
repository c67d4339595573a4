#include "core/correction/constraints.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "core/error.h"

namespace decal {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// TLS fit of a 2-D point set: centroid, major direction t (largest eigenvalue of the
// scatter), normal n, both eigenvalues. Closed form for the 2x2 scatter [a b; b c].
struct LineFit {
  Vector2d m, n, t;
  double lambda1 = 0, lambda2 = 0;  // n^T S n (smallest), t^T S t
  Vector3d lh;                      // (n, -n.m/s)
};

template <class PointAt>
LineFit fit_line(int count, PointAt point_at, double s) {
  LineFit f;
  f.m.setZero();
  for (int k = 0; k < count; ++k) f.m += point_at(k);
  f.m /= count;
  double a = 0, b = 0, c = 0;
  for (int k = 0; k < count; ++k) {
    const Vector2d r = point_at(k) - f.m;
    a += r.x() * r.x();
    b += r.x() * r.y();
    c += r.y() * r.y();
  }
  // major eigenvector from (S - lambda2 I) t = 0, using the better-conditioned row
  const double l2 = 0.5 * (a + c) + std::hypot(0.5 * (a - c), b);
  f.t = a >= c ? Vector2d(l2 - c, b) : Vector2d(b, l2 - a);
  const double tn = f.t.norm();
  f.t = tn > 0 ? Vector2d(f.t / tn) : Vector2d(1, 0);
  f.n = Vector2d(-f.t.y(), f.t.x());
  // lambda1 as a sum of squares (no cancellation), lambda2 from the trace
  double l1 = 0;
  for (int k = 0; k < count; ++k) {
    const double d = f.n.dot(point_at(k) - f.m);
    l1 += d * d;
  }
  f.lambda1 = l1;
  f.lambda2 = a + c - l1;
  f.lh = Vector3d(f.n.x(), f.n.y(), -f.n.dot(f.m) / s);
  return f;
}

// Smallest-eigenvalue eigenvector of a symmetric 3x3 matrix, with all eigenpairs kept for the
// perturbation formula.
struct EigenFit {
  Vector3d mu;  // ascending
  Matrix3d e;   // columns
  Vector3d v() const { return e.col(0); }
};

EigenFit smallest_eigen(const Matrix3d& a) {
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(a);
  return {es.eigenvalues(), es.eigenvectors()};
}

// u such that (dJ/dv) . dv = u^T dA v for v the smallest eigenvector of A (symmetric):
// dv = sum_{j=1,2} e_j e_j^T dA v / (mu_0 - mu_j).
Vector3d eigen_backprop(const EigenFit& f, const Vector3d& dj_dv) {
  Vector3d u = Vector3d::Zero();
  for (int j = 1; j < 3; ++j) {
    const double gap = f.mu(0) - f.mu(j);
    if (gap != 0) u += f.e.col(j) * (dj_dv.dot(f.e.col(j)) / gap);
  }
  return u;
}

double cross_ratio(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  return (c - a).norm() * (d - b).norm() / ((c - b).norm() * (d - a).norm());
}

// Weighted least squares for phi: minimise sum W (D phi + E)^2.
// equal: phi_x = phi_y (D collapses to D_x + D_y). Returns nullopt if singular.
struct FocalRow {
  double dx, dy, e, w;
};
std::optional<Vector2d> solve_phi(const std::vector<FocalRow>& rows, bool equal) {
  if (rows.empty()) return std::nullopt;
  if (equal) {
    double num = 0, den = 0;
    for (const auto& r : rows) {
      const double d = r.dx + r.dy;
      num -= r.w * d * r.e;
      den += r.w * d * d;
    }
    if (!(den > 0)) return std::nullopt;
    return Vector2d(num / den, num / den);
  }
  Eigen::Matrix2d n = Eigen::Matrix2d::Zero();
  Vector2d rhs = Vector2d::Zero();
  for (const auto& r : rows) {
    const Vector2d d(r.dx, r.dy);
    n += r.w * d * d.transpose();
    rhs -= r.w * d * r.e;
  }
  const double det = n.determinant();
  if (!(std::abs(det) > 1e-14 * n.squaredNorm())) return std::nullopt;
  return Vector2d(n.inverse() * rhs);
}

bool well_conditioned_2(const std::vector<FocalRow>& rows) {
  Eigen::Matrix2d n = Eigen::Matrix2d::Zero();
  for (const auto& r : rows) {
    const Vector2d d(r.dx, r.dy);
    n += r.w * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(n);
  return es.eigenvalues()(0) > 1e-6 * es.eigenvalues()(1);
}

}  // namespace

struct ProjectiveConstraints::Work {  // of views [v0, v1), indices from the range's first
  std::vector<Vector2d> y;       // centred points (from v0 N)
  std::vector<LineFit> line;     // per lines_ (from line_begin_[v0])
  std::vector<EigenFit> vp;      // per families_ (from family_begin_[v0])
};

ProjectiveConstraints::ProjectiveConstraints(const Board& board, const Observations& initial,
                                             cv::Size image_size, const ConstraintOptions& options) {
  if (initial.width != board.width || initial.height != board.height)
    throw InputError("corners were read for a " + std::to_string(initial.width) + "x" +
                     std::to_string(initial.height) + " board, the board is " +
                     std::to_string(board.width) + "x" + std::to_string(board.height));
  if (image_size.width <= 0 || image_size.height <= 0) throw InputError("--image-size: must be positive");
  n_ = board.size();
  views_ = static_cast<int>(initial.views.size());
  for (const View& v : initial.views)
    if (static_cast<int>(v.points.size()) != n_ || static_cast<int>(v.weights.size()) != n_)
      throw InputError("view " + v.name + ": " + std::to_string(v.points.size()) + " corners, the board has " +
                       std::to_string(n_));
  centre_ = image_centre(image_size);
  half_diagonal_ = 0.5 * std::hypot(image_size.width, image_size.height);
  s_ = options.normalization_px > 0 ? options.normalization_px : half_diagonal_;

  // Board line families: keep lines collinear on the board; a family gives a vanishing point
  // only if its lines are parallel on the board.
  const std::vector<std::vector<int>> kinds[4] = {board.rows(), board.columns(), board.diagonals(),
                                                  board.antidiagonals()};
  std::vector<std::vector<int>> board_lines[4];
  bool parallel[4];
  Vector2d direction[4];
  auto bp = [&](int i) { return Vector2d(board.points[i].x, board.points[i].y); };
  for (int k = 0; k < 4; ++k) {
    parallel[k] = true;
    bool have_dir = false;
    for (const auto& line : kinds[k]) {
      const LineFit f = fit_line(static_cast<int>(line.size()), [&](int j) { return bp(line[j]); }, 1.0);
      if (!(f.lambda2 > 0) || f.lambda1 > 1e-12 * f.lambda2) continue;  // not straight on the board
      board_lines[k].push_back(line);
      if (!have_dir) {
        direction[k] = f.t;
        have_dir = true;
      } else if (std::abs(direction[k].x() * f.t.y() - direction[k].y() * f.t.x()) > 1e-9) {
        parallel[k] = false;
      }
    }
    if (!have_dir) parallel[k] = false;
  }
  std::vector<std::pair<int, int>> orthogonal_kinds;
  for (auto ab : {std::make_pair(0, 1), std::make_pair(2, 3)})
    if (parallel[ab.first] && parallel[ab.second] &&
        std::abs(direction[ab.first].dot(direction[ab.second])) < 1e-9)
      orthogonal_kinds.push_back(ab);

  // Per view: lines, quadruples, families.
  view_families_.assign(views_, {});
  std::vector<int> family_of_kind(4 * views_, -1);
  line_begin_.assign(views_ + 1, 0);
  quad_begin_.assign(views_ + 1, 0);
  family_begin_.assign(views_ + 1, 0);
  pair_begin_.assign(views_ + 1, 0);
  for (int v = 0; v < views_; ++v) {
    line_begin_[v] = static_cast<int>(lines_.size());
    quad_begin_[v] = static_cast<int>(quads_.size());
    family_begin_[v] = static_cast<int>(families_.size());
    const View& view = initial.views[v];
    auto ip = [&](int i) { return Vector2d(view.points[i].x, view.points[i].y); };
    for (int k = 0; k < 4; ++k) {
      std::vector<int> fam_lines;
      for (const auto& line : board_lines[k]) {
        std::vector<int> present;
        for (int i : line)
          if (view.present(i)) present.push_back(i);
        for (size_t j = 0; j + 3 < line.size(); ++j) {
          const int* q = &line[j];
          if (!(view.present(q[0]) && view.present(q[1]) && view.present(q[2]) && view.present(q[3]))) continue;
          Quad quad;
          for (int t = 0; t < 4; ++t) quad.idx[t] = v * n_ + q[t];
          quad.cr_board = cross_ratio(bp(q[0]), bp(q[1]), bp(q[2]), bp(q[3]));
          const double ad = (ip(q[3]) - ip(q[0])).norm();
          quad.weight = (1.5 * ad) * (1.5 * ad);
          quads_.push_back(quad);
        }
        if (present.size() < 3) continue;
        Line l;
        for (int i : present) l.idx.push_back(v * n_ + i);
        const double len = (ip(present.back()) - ip(present.front())).norm();
        l.weight = 0.25 * len * len;
        l.family = -1;
        fam_lines.push_back(static_cast<int>(lines_.size()));
        lines_.push_back(std::move(l));
      }
      if (parallel[k] && fam_lines.size() >= 2) {
        Family f;
        f.view = v;
        f.kind = k;
        f.lines = fam_lines;
        for (int li : fam_lines) {
          lines_[li].family = static_cast<int>(families_.size());
          f.weight += lines_[li].weight;
        }
        family_of_kind[4 * v + k] = static_cast<int>(families_.size());
        view_families_[v].push_back(static_cast<int>(families_.size()));
        families_.push_back(std::move(f));
      }
    }
  }

  line_begin_[views_] = static_cast<int>(lines_.size());
  quad_begin_[views_] = static_cast<int>(quads_.size());
  family_begin_[views_] = static_cast<int>(families_.size());

  // Degenerate views and the J_FL pairs, from the initial vanishing points.
  Work w;
  const std::vector<double> x0 = pack(initial);
  fit(0, views_, x0.data(), &w);
  auto finite = [&](int fam) {
    const Vector3d vp = w.vp[fam].v();
    return s_ * vp.head<2>().norm() <= options.degenerate_vp_distance * half_diagonal_ * std::abs(vp.z());
  };
  degenerate_.assign(views_, true);
  std::vector<FocalRow> rows;
  for (int v = 0; v < views_; ++v) {
    pair_begin_[v] = static_cast<int>(pairs_.size());
    for (auto ab : orthogonal_kinds) {
      const int fa = family_of_kind[4 * v + ab.first], fb = family_of_kind[4 * v + ab.second];
      if (fa < 0 || fb < 0 || !finite(fa) || !finite(fb)) continue;
      pairs_.push_back({fa, fb, 0.5 * (families_[fa].weight + families_[fb].weight)});
      degenerate_[v] = false;
      const Vector3d va = w.vp[fa].v(), vb = w.vp[fb].v();
      rows.push_back({va.x() * vb.x(), va.y() * vb.y(), va.z() * vb.z(), pairs_.back().weight});
    }
  }
  pair_begin_[views_] = static_cast<int>(pairs_.size());
  equal_focal_ = options.equal_focal || rows.size() < 2 || !well_conditioned_2(rows);
}

std::vector<double> ProjectiveConstraints::pack(const Observations& obs) const {
  std::vector<double> x(2 * static_cast<size_t>(n_) * views_, 0.0);
  for (int v = 0; v < views_; ++v)
    for (int i = 0; i < n_; ++i) {
      x[2 * (v * n_ + i)] = obs.views[v].points[i].x;
      x[2 * (v * n_ + i) + 1] = obs.views[v].points[i].y;
    }
  return x;
}

void ProjectiveConstraints::unpack(const std::vector<double>& x, Observations* obs) const {
  for (int v = 0; v < views_; ++v)
    for (int i = 0; i < n_; ++i)
      if (obs->views[v].present(i)) obs->views[v].points[i] = cv::Point2d(x[2 * (v * n_ + i)], x[2 * (v * n_ + i) + 1]);
}


void ProjectiveConstraints::check_size(size_t got, size_t expected) const {
  if (got != expected)
    throw InputError("constraints: point vector of size " + std::to_string(got) + ", expected " +
                     std::to_string(expected));
}

// Work of views [v0, v1): entries indexed from the range's first point, line and family.
void ProjectiveConstraints::fit(int v0, int v1, const double* x, Work* w) const {
  const int pb = v0 * n_, lb = line_begin_[v0], fb = family_begin_[v0];
  w->y.resize(static_cast<size_t>(n_) * (v1 - v0));
  for (size_t i = 0; i < w->y.size(); ++i) w->y[i] = Vector2d(x[2 * i] - centre_.x, x[2 * i + 1] - centre_.y);
  w->line.resize(line_begin_[v1] - lb);
  for (int l = lb; l < line_begin_[v1]; ++l) {
    const auto& idx = lines_[l].idx;
    w->line[l - lb] = fit_line(static_cast<int>(idx.size()), [&](int j) { return w->y[idx[j] - pb]; }, s_);
  }
  w->vp.resize(family_begin_[v1] - fb);
  for (int f = fb; f < family_begin_[v1]; ++f) {
    Matrix3d m = Matrix3d::Zero();
    for (int l : families_[f].lines) m += lines_[l].weight * w->line[l - lb].lh * w->line[l - lb].lh.transpose();
    w->vp[f - fb] = smallest_eigen(m);
  }
}

TermValues ProjectiveConstraints::evaluate(const std::vector<double>& x, std::vector<double>* grad,
                                           unsigned terms) const {
  check_size(x.size(), 2 * static_cast<size_t>(n_) * views_);
  if (grad) grad->assign(x.size(), 0.0);
  return evaluate_range(0, views_, x.data(), grad ? grad->data() : nullptr, terms, nullptr);
}

TermValues ProjectiveConstraints::evaluate_view(int v, const std::vector<double>& xv,
                                                const std::optional<cv::Vec2d>& phi, std::vector<double>* grad,
                                                unsigned terms) const {
  if (v < 0 || v >= views_) throw InputError("constraints: no view " + std::to_string(v));
  check_size(xv.size(), 2 * static_cast<size_t>(n_));
  if (grad) grad->assign(xv.size(), 0.0);
  return evaluate_range(v, v + 1, xv.data(), grad ? grad->data() : nullptr, terms, phi ? &*phi : nullptr,
                        phi.has_value());
}

// One evaluate_range call: the fits of views [v0, v1) and, when the gradient is asked for,
// dJ/d (points, line coefficients, vanishing points) in the range's local indices. Each term
// adds its value and, by the envelope theorem, its gradient; back_to_points then carries the
// line and vanishing-point gradients down to the points.
struct ProjectiveConstraints::Range {
  Range(const ProjectiveConstraints& cons, int v0, int v1, const double* x, unsigned terms, bool with_grad);
  void straightness(TermValues& out);
  void cross_ratios(TermValues& out);
  void vanishing_points(TermValues& out);
  void horizons(TermValues& out);
  void focal(TermValues& out, const cv::Vec2d* fixed_phi);
  void back_to_points(double* grad);

  const ProjectiveConstraints& cons;
  const int v0, v1;
  const unsigned terms;
  const bool with_grad;
  Work w;
  const int pb, lb, fb;  // the range's first point, line and family
  std::vector<Vector2d> gy;
  std::vector<Vector3d> g_line, g_vp;  // dJ/d lh_l, dJ/d v_F (local indices)
};

ProjectiveConstraints::Range::Range(const ProjectiveConstraints& cons, int v0, int v1, const double* x, unsigned terms,
                                    bool with_grad)
    : cons(cons),
      v0(v0),
      v1(v1),
      terms(terms),
      with_grad(with_grad),
      pb(v0 * cons.n_),
      lb(cons.line_begin_[v0]),
      fb(cons.family_begin_[v0]) {
  cons.fit(v0, v1, x, &w);
  if (with_grad) {
    gy.assign(w.y.size(), Vector2d::Zero());
    g_line.assign(w.line.size(), Vector3d::Zero());
    g_vp.assign(w.vp.size(), Vector3d::Zero());
  }
}

// J_ST: squared distances to the TLS line; envelope: dJ/dy_k = 2 (n.r_k) n.
void ProjectiveConstraints::Range::straightness(TermValues& out) {
  for (int l = lb; l < cons.line_begin_[v1]; ++l) {
    const LineFit& f = w.line[l - lb];
    out.straight += f.lambda1;
    if (with_grad && (terms & kTermStraight))
      for (int k : cons.lines_[l].idx) gy[k - pb] += 2 * f.n.dot(w.y[k - pb] - f.m) * f.n;
  }
}

// J_CR (squared distances: one sqrt and one division per quadruple)
void ProjectiveConstraints::Range::cross_ratios(TermValues& out) {
  for (int qi = cons.quad_begin_[v0]; qi < cons.quad_begin_[v1]; ++qi) {
    const Quad& q = cons.quads_[qi];
    const int ia = q.idx[0] - pb, ib = q.idx[1] - pb, ic = q.idx[2] - pb, id = q.idx[3] - pb;
    const Vector2d& a = w.y[ia];
    const Vector2d& b = w.y[ib];
    const Vector2d& c = w.y[ic];
    const Vector2d& d = w.y[id];
    const Vector2d ca = c - a, db = d - b, cb = c - b, da = d - a;
    const double ac2 = ca.squaredNorm(), bd2 = db.squaredNorm(), bc2 = cb.squaredNorm(), ad2 = da.squaredNorm();
    const double num = ac2 * bd2, den = bc2 * ad2;
    const double inv = 1.0 / (num * den);
    const double cr = std::sqrt(num * num * inv);  // sqrt(num / den)
    const double e = cr - q.cr_board;
    out.cross_ratio += q.weight * e * e;
    if (with_grad && (terms & kTermCrossRatio)) {
      // d log cr = dac/ac + dbd/bd - dbc/bc - dad/ad, dac/ac = (c - a).d(c - a) / ac^2
      const double k = 2 * q.weight * e * cr;
      const double inv_ac2 = bd2 * den * inv, inv_bd2 = ac2 * den * inv;
      const double inv_bc2 = ad2 * num * inv, inv_ad2 = bc2 * num * inv;
      const Vector2d uac = ca * inv_ac2, ubd = db * inv_bd2, ubc = cb * inv_bc2, uad = da * inv_ad2;
      gy[ia] += k * (uad - uac);
      gy[ib] += k * (ubc - ubd);
      gy[ic] += k * (uac - ubc);
      gy[id] += k * (ubd - uad);
    }
  }
}

// J_VP; envelope on v: dJ/d lh_l = 2 w_l (lh_l.v) v.
void ProjectiveConstraints::Range::vanishing_points(TermValues& out) {
  for (int fi = fb; fi < cons.family_begin_[v1]; ++fi) {
    const Vector3d v = w.vp[fi - fb].v();
    for (int l : cons.families_[fi].lines) {
      const double r = w.line[l - lb].lh.dot(v);
      out.vanishing += cons.lines_[l].weight * r * r;
      if (with_grad && (terms & kTermVanishing)) g_line[l - lb] += 2 * cons.lines_[l].weight * r * v;
    }
  }
}

// J_HL; envelope on h: dJ/dv_F = 2 W_F (h.v_F) h.
void ProjectiveConstraints::Range::horizons(TermValues& out) {
  for (int v = v0; v < v1; ++v) {
    const auto& fams = cons.view_families_[v];
    if (fams.size() < 3) continue;
    Matrix3d m = Matrix3d::Zero();
    for (int f : fams) m += cons.families_[f].weight * w.vp[f - fb].v() * w.vp[f - fb].v().transpose();
    const Vector3d h = smallest_eigen(m).v();
    for (int f : fams) {
      const double r = h.dot(w.vp[f - fb].v());
      out.horizon += cons.families_[f].weight * r * r;
      if (with_grad && (terms & kTermHorizon)) g_vp[f - fb] += 2 * cons.families_[f].weight * r * h;
    }
  }
}

// J_FL: phi fixed (no dependence on x), or fitted over the range's pairs (envelope on phi).
void ProjectiveConstraints::Range::focal(TermValues& out, const cv::Vec2d* fixed_phi) {
  const int p0 = cons.pair_begin_[v0], p1 = cons.pair_begin_[v1];
  if (p1 > p0) {
    std::vector<FocalRow> rows;
    rows.reserve(p1 - p0);
    for (int pi = p0; pi < p1; ++pi) {
      const Pair& p = cons.pairs_[pi];
      const Vector3d va = w.vp[p.a - fb].v(), vb = w.vp[p.b - fb].v();
      rows.push_back({va.x() * vb.x(), va.y() * vb.y(), va.z() * vb.z(), p.weight});
    }
    const auto phi = fixed_phi ? std::optional<Vector2d>(Vector2d((*fixed_phi)[0], (*fixed_phi)[1]))
                               : solve_phi(rows, cons.equal_focal_);
    if (phi) {
      for (int r = 0; r < p1 - p0; ++r) {
        const double g = rows[r].dx * (*phi)(0) + rows[r].dy * (*phi)(1) + rows[r].e;
        out.focal += rows[r].w * g * g;
        if (with_grad && (terms & kTermFocal)) {
          const Pair& p = cons.pairs_[p0 + r];
          const Vector3d va = w.vp[p.a - fb].v(), vb = w.vp[p.b - fb].v();
          const Vector3d omega((*phi)(0), (*phi)(1), 1.0);
          g_vp[p.a - fb] += 2 * rows[r].w * g * omega.cwiseProduct(vb);
          g_vp[p.b - fb] += 2 * rows[r].w * g * omega.cwiseProduct(va);
        }
      }
    }
  }
}

// The chain rule from the vanishing points and lines down to the points; grad: 2N (v1 - v0).
void ProjectiveConstraints::Range::back_to_points(double* grad) {
  // v_F -> lh_l: (dJ/dv).dv = u^T dM v, dM = sum w_l (dlh lh^T + lh dlh^T)
  //   => dJ/dlh_l += w_l ((lh_l.v) u + (u.lh_l) v).
  for (int fi = fb; fi < cons.family_begin_[v1]; ++fi) {
    if (g_vp[fi - fb].isZero(0)) continue;
    const EigenFit& e = w.vp[fi - fb];
    const Vector3d u = eigen_backprop(e, g_vp[fi - fb]);
    const Vector3d v = e.v();
    for (int l : cons.families_[fi].lines)
      g_line[l - lb] += cons.lines_[l].weight * (w.line[l - lb].lh.dot(v) * u + u.dot(w.line[l - lb].lh) * v);
  }

  // lh_l = (n, -n.m/s) -> points. dn = t (a_k . dy_k), a_k = ((n.r_k) t + (t.r_k) n)/(l1 - l2);
  // dm = dy_k / N.
  for (int l = lb; l < cons.line_begin_[v1]; ++l) {
    const Vector3d& g = g_line[l - lb];
    if (g.isZero(0)) continue;
    const LineFit& f = w.line[l - lb];
    const auto& idx = cons.lines_[l].idx;
    const double coef_t = g.head<2>().dot(f.t) - g.z() * f.t.dot(f.m) / cons.s_;
    const Vector2d along_n = -g.z() / (cons.s_ * static_cast<double>(idx.size())) * f.n;
    const double gap = f.lambda1 - f.lambda2;
    for (int k : idx) {
      const Vector2d r = w.y[k - pb] - f.m;
      const Vector2d a = (f.n.dot(r) * f.t + f.t.dot(r) * f.n) / gap;
      gy[k - pb] += coef_t * a + along_n;
    }
  }

  for (size_t i = 0; i < gy.size(); ++i) {
    grad[2 * i] = gy[i].x();
    grad[2 * i + 1] = gy[i].y();
  }
}

TermValues ProjectiveConstraints::evaluate_range(int v0, int v1, const double* x, double* grad, unsigned terms,
                                                 const cv::Vec2d* fixed_phi, bool with_focal) const {
  Range range(*this, v0, v1, x, terms, grad != nullptr);
  TermValues out;
  range.straightness(out);
  range.cross_ratios(out);
  range.vanishing_points(out);
  range.horizons(out);
  if (with_focal) range.focal(out, fixed_phi);
  if (grad) range.back_to_points(grad);
  return out;
}

std::optional<cv::Vec2d> ProjectiveConstraints::fitted_phi(const std::vector<double>& x, bool force_equal) const {
  check_size(x.size(), 2 * static_cast<size_t>(n_) * views_);
  if (pairs_.empty()) return std::nullopt;
  Work w;
  fit(0, views_, x.data(), &w);
  std::vector<FocalRow> rows;
  for (const Pair& p : pairs_) {
    const Vector3d va = w.vp[p.a].v(), vb = w.vp[p.b].v();
    rows.push_back({va.x() * vb.x(), va.y() * vb.y(), va.z() * vb.z(), p.weight});
  }
  const auto phi = solve_phi(rows, equal_focal_ || force_equal);
  if (!phi) return std::nullopt;
  return cv::Vec2d((*phi)(0), (*phi)(1));
}

std::optional<cv::Vec2d> ProjectiveConstraints::focal_from_vanishing_points(const std::vector<double>& x,
                                                                             bool force_equal) const {
  const auto phi = fitted_phi(x, force_equal);
  if (!phi || !((*phi)[0] > 0) || !((*phi)[1] > 0)) return std::nullopt;
  return cv::Vec2d(s_ / std::sqrt((*phi)[0]), s_ / std::sqrt((*phi)[1]));
}

}  // namespace decal

// The five projective constraints of Ricolfe-Viala et al. 2013 (seed 1) §III A-E, as one
// smooth objective over the corner positions of all views, with analytic gradients.
//
// A pin-hole (homography) image of a planar board satisfies all five exactly; a distorted
// image does not. Every term is evaluated over four families of board lines per view
// (Board::rows(), columns(), diagonals(), antidiagonals(); the paper's §III-C "horizontal,
// vertical and both diagonals"), in coordinates referred to the image centre
// c = ((W-1)/2, (H-1)/2) (§III-G), homogeneous quantities scaled by s (options
// .normalization_px, default the image half-diagonal): a point y = q - c is (y/s, 1).
//
// Notation for one view: a line l is the set of its present corners y_k (k = 1..N_l, N_l >= 3),
// fitted by total least squares: centroid m_l, unit normal n_l, tangent t_l, scatter
// S_l = sum_k r_k r_k^T (r_k = y_k - m_l) with eigenvalues lambda1 < lambda2 (n_l, t_l);
// homogeneous line  lh_l = (n_l, -n_l.m_l / s).  A family F (lines parallel on the board) has
// the vanishing point v_F = the unit eigenvector of the smallest eigenvalue of
// M_F = sum_{l in F} w_l lh_l lh_l^T (eq. 12-13 in homogeneous form: finite or at infinity
// alike, so near-parallel families are fine).
//
//  J_CR  (eq. 9, cross-ratio)  sum over 4 consecutive present corners a,b,c,d of every line
//        w_q (CR(a,b,c,d) - CR(board a,b,c,d))^2,  CR = |ac| |bd| / (|bc| |ad|).
//        The reference is each quadruple's own board cross ratio, so non-uniform boards work.
//        w_q = (1.5 |ad|_0)^2 (|ad|_0: initial image length): on a uniform board moving the end
//        point by delta px along the line changes CR by delta * 2/(3 |ad|), so
//        sqrt(w_q) |dCR| is that displacement in px.
//  J_ST  (eq. 10-11, straight lines)  sum_l lambda1(S_l) = sum_l sum_k (n_l . r_k)^2: squared
//        orthogonal distances in px^2 to the TLS line (weight 1; the paper's |.| squared to be
//        smooth).
//  J_VP  (eq. 14, vanishing points)  sum_F min_|v|=1 sum_{l in F} w_l (lh_l . v)^2 over
//        families with >= 2 lines. lh.v ~ sin(angle between the line and the direction from its
//        centroid to the vanishing point) (exact for a vanishing point at infinity), so with
//        w_l = (L_l/2)^2 (L_l: initial line length in px) each residual is the displacement in
//        px of the line's end points.
//  J_HL  (eq. 15-16, horizon)  per view with >= 3 vanishing points:
//        min_|h|=1 sum_F W_F (h . v_F)^2,  W_F = sum_{l in F} w_l: an angle eps of v_F off the
//        horizon is commensurate with the family's lines all turning by eps (that is J_VP's
//        scale).
//  J_FL  (eq. 17-21, focal length)  for each pair of families orthogonal on the board (rows /
//        columns; diagonals / antidiagonals on square grids) in each non-degenerate view:
//        g = phi_x va_x vb_x + phi_y va_y vb_y + va_w vb_w  (the paper's eq. 18 with
//        phi = s^2/f^2), phi the weighted least-squares fit over all pairs of all views
//        (eq. 19-20; one common phi when options.equal_focal or when the 2x2 normal matrix is
//        ill-conditioned), J_FL = sum W_pair g^2 (eq. 21), W_pair = (W_a + W_b)/2 for the same
//        reason as J_HL (g is the cosine of the angle between the two back-projected
//        directions when s ~ f).
// The weights w_q, w_l, W_F, W_pair are computed once from the initial points and then held
// constant, so J is a fixed smooth function of the points. Detection weights are not used (a
// present corner counts fully; weight 0 = missing).
//
// Gradients: J_ST, J_VP, J_HL and J_FL contain inner minimisers (the TLS line, v_F, h, phi);
// by the envelope theorem the derivative of each term with respect to its own minimiser is
// zero, so only the explicit dependence is differentiated. The dependence of an inner
// minimiser of one term on the points (lh_l through the eigenvector n_l of S_l, v_F through the
// eigenvector of M_F) is differentiated with the eigenvector perturbation formula
//   d e_0 = sum_{j != 0} e_j e_j^T dA e_0 / (mu_0 - mu_j).
//
// Degenerate views (§III-I): a pair of families is used in J_FL only when both vanishing points
// lie within options.degenerate_vp_distance image half-diagonals of the centre at the initial
// points; a view with no such pair (nearly fronto-parallel board) is excluded from J_FL and
// flagged (degenerate_views()). J_VP and J_HL still apply to it (homogeneous form).
//
// Missing corners: a line uses its present corners when >= 3 remain; a cross ratio needs 4
// consecutive present corners. Board lines whose board points are not collinear are dropped,
// and families whose board lines are not parallel give no vanishing point.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/observations.h"
#include "core/types.h"

namespace decal {

enum ConstraintTerm : unsigned {
  kTermCrossRatio = 1u,
  kTermStraight = 2u,
  kTermVanishing = 4u,
  kTermHorizon = 8u,
  kTermFocal = 16u,
  kTermAll = 31u,
};

struct TermValues {  // each term's value, px^2 (see the weights above)
  double cross_ratio = 0, straight = 0, vanishing = 0, horizon = 0, focal = 0;
  double total() const { return cross_ratio + straight + vanishing + horizon + focal; }
};

struct ConstraintOptions {
  double normalization_px = 0;         // s; <= 0: the image half-diagonal
  double degenerate_vp_distance = 20;  // in image half-diagonals (see "Degenerate views")
  bool equal_focal = false;            // J_FL with fx = fy (one phi)
};

class ProjectiveConstraints {
 public:
  // `initial` fixes the line/quadruple sets (present corners), the weights and the
  // degenerate views. Throws InputError when obs does not match the board.
  ProjectiveConstraints(const Board& board, const Observations& initial, cv::Size image_size,
                        const ConstraintOptions& options = {});

  // x: pixel coordinates of every corner of every view, x[2*(v*N + i) + {0,1}], N = board
  // size (missing corners ignored). Returns all five term values; when grad is given it is
  // set to d(sum of the `terms` selected)/dx (same size as x; zero for missing corners).
  TermValues evaluate(const std::vector<double>& x, std::vector<double>* grad = nullptr,
                      unsigned terms = kTermAll) const;

  // The terms of view v alone with phi = (s^2/fx^2, s^2/fy^2) held fixed in J_FL (no fit of
  // eq. 20): J_v(x_v; phi) = J_CR + J_ST + J_VP + J_HL of view v + sum over v's pairs W g(phi)^2.
  // The whole J at x equals sum_v J_v(x_v; fitted_phi(x)), and for any phi
  // J(x) = min_phi' sum_v J_v(x_v; phi') <= sum_v J_v(x_v; phi), so J separates into
  // independent per-view problems once phi is fixed (core/correction/paper.cc). xv: the view's
  // 2N coordinates, xv[2i + {0,1}] = x[2(vN + i) + {0,1}]; grad (size 2N) as in evaluate().
  // Cost O(N), independent of the number of views.
  // phi nullopt: J_FL left out (what evaluate() does when fitted_phi() is nullopt).
  TermValues evaluate_view(int v, const std::vector<double>& xv, const std::optional<cv::Vec2d>& phi,
                           std::vector<double>* grad = nullptr, unsigned terms = kTermAll) const;

  // phi of eq. 20 (the weighted least-squares fit of J_FL over all pairs of all views, one
  // common value when equal_focal() or force_equal); nullopt when no pair is usable or the fit is singular
  // (then J_FL = 0 in evaluate()).
  std::optional<cv::Vec2d> fitted_phi(const std::vector<double>& x, bool force_equal = false) const;

  std::vector<double> pack(const Observations& obs) const;        // -> x
  void unpack(const std::vector<double>& x, Observations* obs) const;  // x -> points

  // Focal lengths (fx, fy) in px from the vanishing points of x (eq. 19-20, principal point at
  // the centre, no skew), over the non-degenerate views; nullopt when no pair is usable or the
  // fit gives a non-positive 1/f^2. force_equal: one focal length (fx = fy) whatever the
  // constructor chose.
  std::optional<cv::Vec2d> focal_from_vanishing_points(const std::vector<double>& x,
                                                       bool force_equal = false) const;

  const std::vector<bool>& degenerate_views() const { return degenerate_; }
  int focal_pairs() const { return static_cast<int>(pairs_.size()); }
  bool equal_focal() const { return equal_focal_; }
  cv::Point2d centre() const { return centre_; }
  double normalization() const { return s_; }
  int lines() const { return static_cast<int>(lines_.size()); }
  int quadruples() const { return static_cast<int>(quads_.size()); }

 private:
  struct Line {
    std::vector<int> idx;  // global corner indices v*N + i
    int family = 0;        // index into families_
    double weight = 1;     // w_l
  };
  struct Quad {
    int idx[4];
    double cr_board = 0, weight = 1;
  };
  struct Family {
    int view = 0, kind = 0;  // kind 0 rows, 1 columns, 2 diagonals, 3 antidiagonals
    std::vector<int> lines;  // indices into lines_ (>= 2 for a vanishing point)
    double weight = 0;       // W_F
  };
  struct Pair {
    int a = 0, b = 0;        // families_
    double weight = 0;       // W_pair
  };
  struct Work;   // per-evaluation fits of views [v0, v1)
  struct Range;  // one evaluate_range: the fits and the gradients, term by term
  // x: the 2N (v1 - v0) coordinates of views v0..v1-1.
  void fit(int v0, int v1, const double* x, Work* w) const;
  // The terms of views [v0, v1); J_FL with phi fixed when given, else with phi fitted over
  // those views' pairs, or left out when !with_focal. grad: 2N (v1 - v0) values, or null.
  TermValues evaluate_range(int v0, int v1, const double* x, double* grad, unsigned terms,
                            const cv::Vec2d* phi, bool with_focal = true) const;
  void check_size(size_t got, size_t expected) const;

  int n_ = 0, views_ = 0;
  cv::Point2d centre_;
  double s_ = 1, half_diagonal_ = 1;
  std::vector<Line> lines_;
  std::vector<Quad> quads_;
  std::vector<Family> families_;
  std::vector<std::vector<int>> view_families_;  // families with a vanishing point, per view
  std::vector<Pair> pairs_;
  std::vector<bool> degenerate_;
  // lines_, quads_, families_, pairs_ are stored view after view: those of view v are
  // [x_begin_[v], x_begin_[v + 1]) (views_ + 1 entries each).
  std::vector<int> line_begin_, quad_begin_, family_begin_, pair_begin_;
  bool equal_focal_ = false;
};

}  // namespace decal

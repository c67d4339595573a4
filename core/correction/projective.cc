#include "core/correction/projective.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include "core/solve/block_arrow_lm.h"
#include "core/camera/division.h"
#include "core/camera/registry.h"
#include "core/solve/distortion_fit.h"
#include "core/error.h"

namespace decal {
namespace {

// Homography in normalised coordinates: q~ = (q - o) / si, p~ = (p - pbar) / sb,
// H~ with h33 = 1 and the other 8 entries as the view's unknowns.
struct Normaliser {
  cv::Point2d o;      // image centre
  double si = 1;      // image scale
  cv::Point2d pbar;   // board centroid
  double sb = 1;      // board scale

  // Image centre and half the larger side; board centroid and RMS radius (Hartley-style).
  static Normaliser of(const Board& board, cv::Size image_size) {
    Normaliser nz;
    nz.o = image_centre(image_size);
    nz.si = 0.5 * std::max(image_size.width, image_size.height);
    double sx = 0, sy = 0;
    for (const auto& p : board.points) sx += p.x, sy += p.y;
    nz.pbar = {sx / board.size(), sy / board.size()};
    double s2 = 0;
    for (const auto& p : board.points) s2 += (p.x - nz.pbar.x) * (p.x - nz.pbar.x) + (p.y - nz.pbar.y) * (p.y - nz.pbar.y);
    nz.sb = std::sqrt(s2 / board.size());
    if (!(nz.sb > 0)) throw InputError("board points are all equal");
    return nz;
  }

  cv::Matx33d Ti() const { return {1 / si, 0, -o.x / si, 0, 1 / si, -o.y / si, 0, 0, 1}; }
  cv::Matx33d Tb() const { return {1 / sb, 0, -pbar.x / sb, 0, 1 / sb, -pbar.y / sb, 0, 0, 1}; }
  cv::Matx33d pixel_from_normalised(const Eigen::VectorXd& h) const {
    const cv::Matx33d Hn(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0);
    return Ti().inv() * Hn * Tb();
  }
  Eigen::VectorXd normalised_from_pixel(const cv::Matx33d& H) const {
    cv::Matx33d Hn = Ti() * H * Tb().inv();
    Hn *= 1.0 / Hn(2, 2);
    Eigen::VectorXd h(8);
    for (int i = 0; i < 8; ++i) h[i] = Hn.val[i];
    return h;
  }
};

struct PointRef {
  cv::Point2d qd;
  cv::Point2d pn;        // normalised board point
  double sqrt_w = 1;
  Eigen::Matrix2d M = Eigen::Matrix2d::Identity();  // whitening (dU/dq_d)^-1, fixed per round
  int index = 0;         // board index
  bool active = true;    // used in the current solve (see the growing region below)
};

// A corner is dropped when the fitted map stretches its neighbourhood more than this
// (|dU/dq_d| largest singular value): incidence near 90 deg, where the pin-hole image is
// at infinity and no Pixel-domain model can place it (e.g. an equidistant lens beyond
// ~82 deg). Stereographic f = 250 at 77 deg stretches by 12.
constexpr double kMaxStretch = 50.0;

// The unknowns shared by all views: the division coefficients and (optionally) the
// centre offset from its start, in units of kCentreScale px (keeps NLopt well scaled).
constexpr double kCentreScale = 100.0;

struct Shared {
  int terms;
  bool free_centre;
  bool focal = false;  // J_FL on: phi / f_ref^2 is the last shared unknown
  cv::Point2d centre0;
  mutable Eigen::VectorXd applied;  // skip set_params when xs is unchanged
  void apply(const Eigen::VectorXd& xs, DivisionModel& m) const {
    if (applied.size() == xs.size() && applied == xs) return;
    applied = xs;
    m.set_params(std::vector<double>(xs.data(), xs.data() + terms));
    if (free_centre)
      m.set_centre({centre0.x + kCentreScale * xs[terms], centre0.y + kCentreScale * xs[terms + 1]});
    else
      m.set_centre(centre0);
  }
  int phi_index() const { return terms + (free_centre ? 2 : 0); }
  int size() const { return phi_index() + (focal ? 1 : 0); }
};

// sigma_1 of a 2x2 matrix: sigma_1^2 = (F + sqrt(F^2 - 4 det^2)) / 2, F = |J|_F^2.
double largest_singular_value(const Eigen::Matrix2d& J) {
  const double F = J.squaredNorm(), det = J.determinant();
  return std::sqrt(0.5 * (F + std::sqrt(std::max(0.0, F * F - 4.0 * det * det))));
}

cv::Point2d apply_h(const cv::Matx33d& H, const cv::Point2d& p) {
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  return {(H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w};
}

// correct_with_terms, stage by stage: the set-up (each view's corners and start
// homography), the residuals, the start of the coefficients, the growing region, the
// centre and J_FL freed, the final rounds and the result. The stages share the state below.
class TermsFit {
 public:
  TermsFit(const Board& board, const Observations& obs, cv::Size image_size, const ProjectiveOptions& options,
           const ProjectiveCorrection* warm);
  TermsFit(const TermsFit&) = delete;
  TermsFit& operator=(const TermsFit&) = delete;

  Eigen::VectorXd start();
  void grow(Eigen::VectorXd& xs);
  void free_centre(Eigen::VectorXd& xs);
  void start_focal(Eigen::VectorXd& xs);
  double converge(Eigen::VectorXd& xs, bool candidate);
  ProjectiveCorrection finish(const Eigen::VectorXd& xs, double cost, std::chrono::steady_clock::time_point t0);

 private:
  bool residuals(int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& h, Eigen::VectorXd& r, Eigen::MatrixXd* Js,
                 Eigen::MatrixXd* Jb);
  int activate(const Eigen::VectorXd& xs, double radius);
  void reweight(const Eigen::VectorXd& xs);

  const Board& board;
  const Observations& obs;
  cv::Size image_size;
  const ProjectiveOptions& options;
  const ProjectiveCorrection* warm;
  const Normaliser nz;
  const cv::Point2d centre0;
  const double cai_radius;
  std::vector<std::vector<PointRef>> pts;
  std::vector<Eigen::VectorXd> xb;  // the views' normalised homographies
  int cai_points = 0, total_points = 0;
  double far = 0;                   // the farthest corner from centre0
  DivisionModel model;
  Shared sh;
  // J_FL state (focal_weight > 0, from the J_FL rounds on): residual scale, pairs used.
  FocalScale fscale;
  std::vector<std::array<bool, 2>> fuse;
  bool exact = false;  // residual q_d - U^-1(H p) (else the whitened M (U(q_d) - H p))
  BlockArrowProblem prob;
  LmSettings lm, stage;  // the final solve's; the intermediate stages', which only need to reach the right basin
  int iterations = 0;
  ProjectiveCorrection out;
};

// Set-up: per-view point lists and initial homographies from the central points.
TermsFit::TermsFit(const Board& board, const Observations& obs, cv::Size image_size, const ProjectiveOptions& options,
                   const ProjectiveCorrection* warm)
    : board(board),
      obs(obs),
      image_size(image_size),
      options(options),
      warm(warm),
      nz(Normaliser::of(board, image_size)),
      centre0(warm ? warm->model->centre() : options.centre_init.value_or(nz.o)),
      cai_radius(0.3 * std::min(image_size.width, image_size.height)),
      pts(obs.views.size()),
      model(options.terms),
      sh{options.terms, false, false, centre0, {}},
      fuse(obs.views.size(), {false, false}) {
  for (size_t v = 0; v < obs.views.size(); ++v) {
    const View& view = obs.views[v];
    if (int(view.points.size()) != board.size()) throw InputError("view '" + view.name + "' has the wrong point count");
    std::vector<cv::Point2f> bp_all, qd_all, bp_c, qd_c;
    for (int i = 0; i < board.size(); ++i) {
      if (!view.present(i)) continue;
      PointRef pr;
      pr.qd = view.points[i];
      pr.pn = {(board.points[i].x - nz.pbar.x) / nz.sb, (board.points[i].y - nz.pbar.y) / nz.sb};
      pr.sqrt_w = std::sqrt(view.weights[i]);
      pr.index = i;
      pts[v].push_back(pr);
      bp_all.emplace_back(float(board.points[i].x), float(board.points[i].y));
      qd_all.emplace_back(float(pr.qd.x), float(pr.qd.y));
      if (std::hypot(pr.qd.x - centre0.x, pr.qd.y - centre0.y) < cai_radius) {
        bp_c.push_back(bp_all.back());
        qd_c.push_back(qd_all.back());
      }
    }
    if (pts[v].size() < 8) throw NumericalError("view '" + view.name + "' has fewer than 8 corners");
    total_points += int(pts[v].size());
    const bool use_central = bp_c.size() >= 12;
    if (use_central) cai_points += int(bp_c.size());
    if (warm) {  // homographies from the warm start
      xb.push_back(nz.normalised_from_pixel(warm->homographies[v]));
      continue;
    }
    cv::Mat H = use_central ? cv::findHomography(bp_c, qd_c, 0) : cv::findHomography(bp_all, qd_all, 0);
    if (H.empty() && use_central) {  // central corners degenerate (e.g. nearly one row)
      cai_points -= int(bp_c.size());
      H = cv::findHomography(bp_all, qd_all, 0);
    }
    if (H.empty()) throw NumericalError("view '" + view.name + "': no homography (degenerate corners)");
    xb.push_back(nz.normalised_from_pixel(cv::Matx33d(H)));
  }
  if (obs.views.empty()) throw NumericalError("projective correction: no views");

  model.set_domain(DistortionModel::Domain::Pixel);
  fscale.image_centre = {nz.o.x, nz.o.y};
  fscale.image_scale = nz.si;
  fscale.sqrt_w = std::sqrt(options.focal_weight);
  prob.block_sizes.assign(obs.views.size(), 8);
  prob.residuals = [this](int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& h, Eigen::VectorXd& r,
                          Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) { return residuals(b, xs, h, r, Js, Jb); };
  for (const auto& P : pts)
    for (const auto& pr : P) far = std::max(far, std::hypot(pr.qd.x - centre0.x, pr.qd.y - centre0.y));
  lm.max_iterations = options.max_iterations;
  stage = lm;
  stage.max_iterations = std::min(lm.max_iterations, 20);
  stage.relative_tolerance = 1e-6;
}

// View b's residuals: whitened on the undistorted side, or exact on the distorted side;
// then its J_FL rows.
bool TermsFit::residuals(int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& h, Eigen::VectorXd& r,
                         Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) {
  sh.apply(xs, model);
  const auto& P = pts[b];
  const int m = int(P.size());
  const int nfl = sh.focal ? int(fuse[b][0]) + int(fuse[b][1]) : 0;  // J_FL rows (0 when off)
  r.resize(2 * m + nfl);
  if (Js) Js->resize(2 * m + nfl, sh.size());
  if (Jb) Jb->resize(2 * m + nfl, 8);
  if (Js && sh.focal) Js->col(sh.phi_index()).setZero();
  Eigen::Matrix2d Jc;
  Matrix2Xd Jp;
  if (nfl > 0) {
    double rf[2];
    Eigen::Matrix<double, 2, 8> Jfh;
    Eigen::Vector2d Jfp;
    Eigen::Matrix2d Jfc;
    const cv::Point2d c = model.centre();
    const Eigen::Matrix<double, 8, 1> h8 = h;
    focal_pair_residuals(h8, {c.x, c.y}, xs[sh.phi_index()], fscale, fuse[b].data(), rf, Jb ? &Jfh : nullptr,
                         Js ? &Jfp : nullptr, Js ? &Jfc : nullptr);
    for (int k = 0; k < nfl; ++k) {
      r[2 * m + k] = rf[k];
      if (Jb) Jb->row(2 * m + k) = Jfh.row(k);
      if (Js) {
        Js->row(2 * m + k).setZero();
        if (sh.free_centre) Js->block<1, 2>(2 * m + k, sh.terms) = Jfc.row(k) * kCentreScale;
        (*Js)(2 * m + k, sh.phi_index()) = Jfp[k];
      }
    }
  }
  for (int i = 0; i < m; ++i) {
    const PointRef& pr = P[i];
    if (!pr.active) {
      r.segment<2>(2 * i).setZero();
      if (Js) Js->middleRows(2 * i, 2).setZero();
      if (Jb) Jb->middleRows(2 * i, 2).setZero();
      continue;
    }
    const double x = pr.pn.x, y = pr.pn.y;
    const double nx = h[0] * x + h[1] * y + h[2], ny = h[3] * x + h[4] * y + h[5], w = h[6] * x + h[7] * y + 1.0;
    if (!(std::abs(w) > 1e-12)) return false;
    const Eigen::Vector2d pred(nz.o.x + nz.si * nx / w, nz.o.y + nz.si * ny / w);
    Eigen::Matrix2d SM;  // d r / d U(q_d) (whitened) or d r / d q_d-predicted (exact), times -1
    if (exact) {
      Eigen::Matrix2d Jin;
      auto d = model.distort_with_jacobians_near({pred.x(), pred.y()}, pr.qd, Jb ? &Jin : nullptr, Js ? &Jp : nullptr,
                                  Js && sh.free_centre ? &Jc : nullptr);
      if (!d) return false;
      r[2 * i] = pr.sqrt_w * (pr.qd.x - d->x);
      r[2 * i + 1] = pr.sqrt_w * (pr.qd.y - d->y);
      if (Js) {
        Js->block(2 * i, 0, 2, sh.terms) = -pr.sqrt_w * Jp;
        if (sh.free_centre) Js->block<2, 2>(2 * i, sh.terms) = -pr.sqrt_w * Jc * kCentreScale;
      }
      if (Jb) SM = pr.sqrt_w * Jin;
    } else {
      auto u = model.undistort_with_jacobians(pr.qd, nullptr, Js ? &Jp : nullptr, Js ? &Jc : nullptr);
      if (!u) return false;
      SM = pr.sqrt_w * pr.M;
      r.segment<2>(2 * i) = SM * (Eigen::Vector2d(u->x, u->y) - pred);
      if (Js) {
        Js->block(2 * i, 0, 2, sh.terms) = SM * Jp;
        if (sh.free_centre) Js->block<2, 2>(2 * i, sh.terms) = SM * Jc * kCentreScale;
      }
    }
    if (Jb) {
      Eigen::Matrix<double, 2, 8> dp;
      const double iw = nz.si / w;
      dp << x * iw, y * iw, iw, 0, 0, 0, -nx / w * x * iw, -nx / w * y * iw,
            0, 0, 0, x * iw, y * iw, iw, -ny / w * x * iw, -ny / w * y * iw;
      Jb->block<2, 8>(2 * i, 0) = -SM * dp;
    }
  }
  return true;
}

// (De)activates the corners: inside `radius` about the start centre, inside the map's
// valid region and below kMaxStretch. Returns the number active.
int TermsFit::activate(const Eigen::VectorXd& xs, double radius) {
  sh.apply(xs, model);
  int n = 0;
  for (auto& P : pts)
    for (auto& pr : P) {
      Eigen::Matrix2d J;
      pr.active = std::hypot(pr.qd.x - centre0.x, pr.qd.y - centre0.y) <= radius &&
                  model.undistort_with_jacobians(pr.qd, &J, nullptr, nullptr) &&
                  largest_singular_value(J) < kMaxStretch;
      n += pr.active;
    }
  return n;
}

void TermsFit::reweight(const Eigen::VectorXd& xs) {
  sh.apply(xs, model);
  for (auto& P : pts)
    for (auto& pr : P) {
      Eigen::Matrix2d J;
      if (pr.active && model.undistort_with_jacobians(pr.qd, &J, nullptr, nullptr)) pr.M = J.inverse();
    }
}

// Round 0: centre fixed, unweighted (undistorted side). Start: Fitzgibbon's linear
// estimate of the coefficients with the central homographies' predictions H_v p standing
// for q_o:  (q_o - c) sum_k l_k s^k = (q_d - c) - (q_o - c)  (least squares over all
// corners); the identity distortion when that start is not valid for every corner.
// A warm start's coefficients, padded with zeros, instead.
Eigen::VectorXd TermsFit::start() {
  Eigen::VectorXd xs = Eigen::VectorXd::Zero(options.terms);
  prob.n_shared = sh.size();
  if (warm) {
    const auto p = warm->model->params();
    for (size_t k = 0; k < p.size() && int(k) < options.terms; ++k) xs[k] = p[k];
    return xs;
  }
  Eigen::MatrixXd A(2 * total_points, options.terms);
  Eigen::VectorXd rhs(2 * total_points);
  int row = 0;
  const double L = model.norm_length();
  for (size_t v = 0; v < pts.size(); ++v) {
    const cv::Matx33d H = nz.pixel_from_normalised(xb[v]);
    for (const auto& pr : pts[v]) {
      const cv::Point2d P(pr.pn.x * nz.sb + nz.pbar.x, pr.pn.y * nz.sb + nz.pbar.y);
      const cv::Point2d qo = apply_h(H, P);
      const Eigen::Vector2d o(qo.x - centre0.x, qo.y - centre0.y), d(pr.qd.x - centre0.x, pr.qd.y - centre0.y);
      const double s = d.squaredNorm() / (L * L);
      double sk = 1.0;
      for (int k = 0; k < options.terms; ++k) {
        sk *= s;
        A(row, k) = o.x() * sk;
        A(row + 1, k) = o.y() * sk;
      }
      rhs.segment<2>(row) = d - o;
      row += 2;
    }
  }
  const Eigen::VectorXd l0 = A.colPivHouseholderQr().solve(rhs);
  double cost0;
  if (l0.allFinite() && block_arrow_cost(prob, l0, xb, cost0, nullptr, nullptr)) {
    double cost_id;
    if (!block_arrow_cost(prob, xs, xb, cost_id, nullptr, nullptr) || cost0 < cost_id) xs = l0;
  }
  return xs;
}

// Growing region: solve on the corners within a radius that grows by 1.3 from the CAI
// radius to the farthest corner, each stage starting from the last, so that a strongly
// distorted periphery cannot drag the start into a wrong basin; corners the current map
// cannot place (kMaxStretch, valid region) wait for a later stage or stay out. A warm start
// skips it.
void TermsFit::grow(Eigen::VectorXd& xs) {
  {
    double cost_start;
    activate(xs, std::numeric_limits<double>::infinity());
    if (block_arrow_cost(prob, xs, xb, cost_start, nullptr, nullptr)) out.stats.objective_before = cost_start;
  }
  for (double radius = cai_radius; !warm; radius *= 1.3) {
    if (activate(xs, radius) >= 8) {
      auto rep0 = solve_block_arrow(prob, xs, xb, stage);
      iterations += rep0.iterations;
    }
    if (radius >= far) break;
  }
}

// Then the centre is freed.
void TermsFit::free_centre(Eigen::VectorXd& xs) {
  sh.free_centre = true;
  Eigen::VectorXd xs2 = Eigen::VectorXd::Zero(sh.size());
  xs2.head(options.terms) = xs;
  xs = xs2;
  prob.n_shared = sh.size();
}

// J_FL (focal_weight > 0): the pairs of vanishing points usable (degenerate views out),
// f_ref and the start of phi, judged here once (every corner in) and held fixed; a warm
// start keeps its own so that the BIC candidates minimise the same objective.
void TermsFit::start_focal(Eigen::VectorXd& xs) {
  sh.apply(xs, model);
  double phi0 = 1.0;
  if (warm && warm->focal_px) {
    fscale.f_ref = warm->focal_reference_px;
    fuse = warm->focal_pair_used;
    phi0 = (*warm->focal_px / fscale.f_ref) * (*warm->focal_px / fscale.f_ref);
  } else {
    const double half_diagonal = 0.5 * std::hypot(double(image_size.width), double(image_size.height));
    const Eigen::Vector2d ct((model.centre().x - nz.o.x) / nz.si, (model.centre().y - nz.o.y) / nz.si);
    auto finite = [&](const Eigen::Vector3d& vp) {
      return nz.si * vp.head<2>().norm() <= kFocalVpDistance * half_diagonal * std::abs(vp.z());
    };
    std::vector<double> f2s;
    for (size_t v = 0; v < xb.size(); ++v) {
      const Eigen::VectorXd& hv = xb[v];
      const Eigen::Vector3d v1(hv[0], hv[3], hv[6]), v2(hv[1], hv[4], hv[7]);
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d a = k == 0 ? v1 : Eigen::Vector3d(v1 + v2), bb = k == 0 ? v2 : Eigen::Vector3d(v1 - v2);
        const double f2 = nz.si * nz.si * focal_squared_from_vanishing_points(a, bb, ct);
        fuse[v][k] = finite(a) && finite(bb) && std::isfinite(f2) && f2 > 0;
        if (fuse[v][k]) f2s.push_back(f2);
      }
    }
    if (f2s.empty())
      throw NumericalError("projective correction: all " + std::to_string(xb.size()) +
                           " views are degenerate for the focal-length regulariser J_FL (vanishing points at "
                           "infinity: nearly fronto-parallel boards, Ricolfe-Viala 2013 §III-I); use --focal-weight 0");
    std::vector<double> sorted = f2s;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    fscale.f_ref = std::sqrt(sorted[sorted.size() / 2]);
    double mean = 0;
    for (double f2 : f2s) mean += f2 / double(f2s.size());
    phi0 = mean / (fscale.f_ref * fscale.f_ref);  // the least-squares phi for these homographies
  }
  sh.focal = true;
  Eigen::VectorXd xs2(sh.size());
  xs2.head(xs.size()) = xs;
  xs2[sh.phi_index()] = phi0;
  xs = xs2;
  prob.n_shared = sh.size();
}

// A whitened round (cheap: no inverse of U) brings a cold start near the optimum; then
// the exact distorted-side error, whose minimum is not biased by the curvature of U at
// noisy q_d (the whitened form is: at sigma = 0.5 px, stereographic f = 250, it left the
// corrected points 2.6 px from the truth; the exact form 0.6 px). Returns the cost.
double TermsFit::converge(Eigen::VectorXd& xs, bool candidate) {
  activate(xs, std::numeric_limits<double>::infinity());
  if (!warm) {
    reweight(xs);
    auto rep = solve_block_arrow(prob, xs, xb, stage);
    iterations += rep.iterations;
    activate(xs, std::numeric_limits<double>::infinity());
  }
  exact = true;
  iterations += solve_block_arrow(prob, xs, xb, candidate ? stage : lm).iterations;
  // NLopt's L-BFGS after the converged LM, a check that LM stopped at a minimum: it moves
  // the corrected points' error to the truth by < 0.003 px (5 seeds x 10 cases).
  if (options.nlopt_polish && !candidate) polish_block_arrow_nlopt(prob, xs, xb, 10);
  double cost;
  int nres = 0;
  if (!block_arrow_cost(prob, xs, xb, cost, nullptr, nullptr, &nres))
    throw NumericalError("projective correction diverged (points left the distortion's valid region)");
  return cost;
}

// The result: the map, J_FL's figures, the corrected corners (H_v p) and the statistics.
ProjectiveCorrection TermsFit::finish(const Eigen::VectorXd& xs, double cost,
                                      std::chrono::steady_clock::time_point t0) {
  sh.apply(xs, model);
  if (sh.focal) {
    out.focal_reference_px = fscale.f_ref;
    out.focal_pair_used = fuse;
    const double phi = xs[sh.phi_index()];
    if (phi > 0) out.focal_px = fscale.f_ref * std::sqrt(phi);
    else out.warnings.push_back("J_FL: the fitted common focal length^2 is not positive");
    const cv::Point2d c = model.centre();
    for (size_t v = 0; v < xb.size(); ++v) {
      double rf[2];
      const Eigen::Matrix<double, 8, 1> h8 = xb[v];
      const int n = focal_pair_residuals(h8, {c.x, c.y}, phi, fscale, fuse[v].data(), rf, nullptr, nullptr, nullptr);
      for (int k = 0; k < n; ++k) out.focal_cost += rf[k] * rf[k];
      out.focal_pairs += n;
      if (n == 0) {
        out.focal_degenerate_views.push_back(int(v));
        out.warnings.push_back("view '" + obs.views[v].name +
                               "': vanishing points at infinity (nearly fronto-parallel board): excluded from J_FL");
      }
    }
  }
  out.model = std::shared_ptr<DistortionModel>(model.clone());
  out.corrected = obs;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    const cv::Matx33d H = nz.pixel_from_normalised(xb[v]);
    out.homographies.push_back(H);
    auto& view = out.corrected.views[v];
    for (int i = 0; i < board.size(); ++i)
      view.points[i] = apply_h(H, {board.points[i].x, board.points[i].y});
    for (const auto& pr : pts[v])
      if (!pr.active) {
        view.weights[pr.index] = 0.0;  // not placed by the map: reported, left out
        ++out.excluded_points;
        --total_points;
      }
  }
  out.stats.kind = "projective";
  out.stats.cai_radius_px = cai_radius;
  out.stats.cai_points = cai_points;
  out.stats.moved_points = total_points;
  out.stats.objective_after = cost;
  out.stats.iterations = iterations;
  out.rms_px = std::sqrt((cost - out.focal_cost) / std::max(1, total_points));  // over the corners used, J_FL not
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.residual_count = 2 * total_points + out.focal_pairs;  // 2 per corner used + the J_FL rows
  return std::move(out);
}

// `warm`: a correction with as many or fewer coefficients to start from (its centre,
// coefficients padded with zeros, homographies); the growing-region start is then skipped.
// `candidate`: a fit for the BIC choice only: solved to 1e-6 relative (J to ~1e-3 of the
// BIC's margin ln(N) s^2), not polished; the chosen one is then finished from there.
ProjectiveCorrection correct_with_terms(const Board& board, const Observations& obs, cv::Size image_size,
                                        const ProjectiveOptions& options, const ProjectiveCorrection* warm = nullptr,
                                        bool candidate = false) {
  const auto t0 = std::chrono::steady_clock::now();
  if (int(board.points.size()) != board.size()) throw InputError("board has no points");
  TermsFit fit(board, obs, image_size, options, warm);
  Eigen::VectorXd xs = fit.start();
  fit.grow(xs);
  if (options.free_centre) fit.free_centre(xs);
  if (options.focal_weight > 0) fit.start_focal(xs);
  const double cost = fit.converge(xs, candidate);
  return fit.finish(xs, cost, t0);
}

// The projective correction with any differentiable Pixel-domain family (poly-*, rational,
// division through its implicit distort Jacobians), on the distorted side exactly:
//   J = sum_v sum_i w_vi |q_d,vi - D(H_v p_i)|^2,
// started from a division correction `base` (its homographies, and the family fitted to
// its q_d -> q_o pairs by core/solve/distortion_fit.h). Radial families move their centre; the
// rational family keeps base's centre and its linear/projective part at the identity
// (a14 a15 a16 a24 a25 a26 a34 a35 a36 = 1 0 0 0 1 0 0 0 1: identity to first order at c,
// the gauge that the homographies would otherwise absorb).
ProjectiveCorrection correct_with_family(const Board& board, const Observations& obs, cv::Size image_size,
                                         const ProjectiveOptions& options, const ProjectiveCorrection& base) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<DistortionModel> model =
      make_distortion_model(options.family, {}, DistortionModel::Domain::Pixel, base.model->centre());
  const DistortionModel* diff = model.get();
  // A family with a gauge keeps the division centre (its centre is a gauge too) and the gauge
  // parameters at the identity, which the model's default parameters are.
  const bool gauged = !options.family_gauge.empty();
  // Start: the family fitted to the division correction's pairs.
  std::vector<cv::Point2d> qd_all, qo_all;
  for (size_t v = 0; v < obs.views.size(); ++v)
    for (int i = 0; i < board.size(); ++i)
      if (obs.views[v].present(i)) {
        qd_all.push_back(obs.views[v].points[i]);
        qo_all.push_back(base.corrected.views[v].points[i]);
      }
  const std::vector<int> fixed = options.family_gauge;
  DistortionFitOptions fo;
  fo.fit_centre = options.family_fit_centre;
  fo.fixed_params = fixed;
  if (gauged) {
    // the closed form ignores the gauge; fit the free entries from the identity instead
    std::unique_ptr<DistortionModel> m2 = model->clone();
    DistortionFitResult fr = fit_distortion_lm(*m2, qd_all, qo_all, fo);
    model = std::move(m2);
  } else {
    model = fit_distortion(*model, qd_all, qo_all, image_size, fo).model->clone();
  }
  diff = model.get();
  const std::vector<double> p0 = model->params();
  std::vector<int> free;
  for (int k = 0; k < int(p0.size()); ++k)
    if (std::find(fixed.begin(), fixed.end(), k) == fixed.end()) free.push_back(k);
  const int nf = int(free.size());
  const bool free_centre = options.family_fit_centre && options.free_centre;
  const cv::Point2d c0 = model->centre();

  const Normaliser nz = Normaliser::of(board, image_size);
  std::vector<std::vector<PointRef>> pts(obs.views.size());
  std::vector<Eigen::VectorXd> xb;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    for (int i = 0; i < board.size(); ++i) {
      if (!obs.views[v].present(i)) continue;
      PointRef pr;
      pr.qd = obs.views[v].points[i];
      pr.pn = {(board.points[i].x - nz.pbar.x) / nz.sb, (board.points[i].y - nz.pbar.y) / nz.sb};
      pr.sqrt_w = std::sqrt(obs.views[v].weights[i]);
      pts[v].push_back(pr);
    }
    xb.push_back(nz.normalised_from_pixel(base.homographies[v]));
  }
  Eigen::VectorXd applied;
  auto apply = [&](const Eigen::VectorXd& xs) {
    if (applied.size() == xs.size() && applied == xs) return;
    applied = xs;
    std::vector<double> p = p0;
    for (int k = 0; k < nf; ++k) p[free[k]] = xs[k];
    model->set_params(p);
    if (free_centre) model->set_centre({c0.x + kCentreScale * xs[nf], c0.y + kCentreScale * xs[nf + 1]});
  };
  BlockArrowProblem prob;
  prob.n_shared = nf + (free_centre ? 2 : 0);
  prob.block_sizes.assign(obs.views.size(), 8);
  prob.residuals = [&](int b, const Eigen::VectorXd& xs, const Eigen::VectorXd& h, Eigen::VectorXd& r,
                       Eigen::MatrixXd* Js, Eigen::MatrixXd* Jb) {
    apply(xs);
    const auto& P = pts[b];
    const int m = int(P.size());
    r.resize(2 * m);
    if (Js) Js->resize(2 * m, prob.n_shared);
    if (Jb) Jb->resize(2 * m, 8);
    Eigen::Matrix2d Jin, Jc;
    Matrix2Xd Jp;
    for (int i = 0; i < m; ++i) {
      const PointRef& pr = P[i];
      const double x = pr.pn.x, y = pr.pn.y;
      const double nx = h[0] * x + h[1] * y + h[2], ny = h[3] * x + h[4] * y + h[5], w = h[6] * x + h[7] * y + 1.0;
      if (!(std::abs(w) > 1e-12)) return false;
      const cv::Point2d pred(nz.o.x + nz.si * nx / w, nz.o.y + nz.si * ny / w);
      auto d = diff->distort_with_jacobians(pred, (Js || Jb) ? &Jin : nullptr, Js ? &Jp : nullptr,
                                            Js && free_centre ? &Jc : nullptr);
      if (!d) return false;
      r[2 * i] = pr.sqrt_w * (pr.qd.x - d->x);
      r[2 * i + 1] = pr.sqrt_w * (pr.qd.y - d->y);
      if (Js) {
        for (int k = 0; k < nf; ++k) Js->block<2, 1>(2 * i, k) = -pr.sqrt_w * Jp.col(free[k]);
        if (free_centre) Js->block<2, 2>(2 * i, nf) = -pr.sqrt_w * Jc * kCentreScale;
      }
      if (Jb) {
        Eigen::Matrix<double, 2, 8> dp;
        const double iw = nz.si / w;
        dp << x * iw, y * iw, iw, 0, 0, 0, -nx / w * x * iw, -nx / w * y * iw,
              0, 0, 0, x * iw, y * iw, iw, -ny / w * x * iw, -ny / w * y * iw;
        Jb->block<2, 8>(2 * i, 0) = -pr.sqrt_w * Jin * dp;
      }
    }
    return true;
  };
  Eigen::VectorXd xs = Eigen::VectorXd::Zero(prob.n_shared);
  for (int k = 0; k < nf; ++k) xs[k] = p0[free[k]];
  LmSettings lm;
  lm.max_iterations = options.max_iterations;
  auto rep = solve_block_arrow(prob, xs, xb, lm);
  if (options.nlopt_polish) polish_block_arrow_nlopt(prob, xs, xb, 50);
  double cost;
  int nres = 0;
  if (!block_arrow_cost(prob, xs, xb, cost, nullptr, nullptr, &nres))
    throw NumericalError("projective correction diverged (points left the distortion's valid region)");
  apply(xs);
  ProjectiveCorrection out;
  out.model = std::shared_ptr<DistortionModel>(model->clone());
  out.corrected = obs;
  for (size_t v = 0; v < obs.views.size(); ++v) {
    const cv::Matx33d H = nz.pixel_from_normalised(xb[v]);
    out.homographies.push_back(H);
    for (int i = 0; i < board.size(); ++i)
      out.corrected.views[v].points[i] = apply_h(H, {board.points[i].x, board.points[i].y});
  }
  out.stats = base.stats;
  out.stats.objective_after = cost;
  out.stats.iterations = base.stats.iterations + rep.iterations;
  out.rms_px = std::sqrt(cost / std::max(1, nres / 2));
  out.residual_count = nres;
  out.seconds = base.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

double focal_squared_from_vanishing_points(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector2d& c, Eigen::Vector3d* d_a, Eigen::Vector3d* d_b,
                                           Eigen::Vector2d* d_c) {
  // g = -N / D,  N = (ax - cx az)(bx - cx bz) + (ay - cy az)(by - cy bz),  D = az bz
  const double ux = a.x() - c.x() * a.z(), uy = a.y() - c.y() * a.z();
  const double vx = b.x() - c.x() * b.z(), vy = b.y() - c.y() * b.z();
  const double N = ux * vx + uy * vy, D = a.z() * b.z();
  const double g = -N / D;
  if (d_a) *d_a = Eigen::Vector3d(-vx / D, -vy / D, (c.x() * vx + c.y() * vy) / D + N * b.z() / (D * D));
  if (d_b) *d_b = Eigen::Vector3d(-ux / D, -uy / D, (c.x() * ux + c.y() * uy) / D + N * a.z() / (D * D));
  if (d_c) *d_c = Eigen::Vector2d((a.z() * vx + b.z() * ux) / D, (a.z() * vy + b.z() * uy) / D);
  return g;
}

int focal_pair_residuals(const Eigen::Matrix<double, 8, 1>& h, const Eigen::Vector2d& centre, double phi_scaled,
                         const FocalScale& s, const bool use[2], double r[2], Eigen::Matrix<double, 2, 8>* J_h,
                         Eigen::Vector2d* J_phi, Eigen::Matrix2d* J_c) {
  const Eigen::Vector3d v1(h[0], h[3], h[6]), v2(h[1], h[4], h[7]);
  const Eigen::Vector2d ct = (centre - s.image_centre) / s.image_scale;
  const double si2 = s.image_scale * s.image_scale;
  const double dr_dg = s.sqrt_w * si2 / (2 * s.f_ref);
  int rows = 0;
  for (int k = 0; k < 2; ++k) {
    if (!use[k]) continue;
    const Eigen::Vector3d a = k == 0 ? v1 : Eigen::Vector3d(v1 + v2), b = k == 0 ? v2 : Eigen::Vector3d(v1 - v2);
    Eigen::Vector3d ga, gb;
    Eigen::Vector2d gc;
    const double g = focal_squared_from_vanishing_points(a, b, ct, &ga, &gb, &gc);
    r[rows] = s.sqrt_w * (si2 * g - s.f_ref * s.f_ref * phi_scaled) / (2 * s.f_ref);
    if (J_h) {
      // d/dv1, d/dv2: pair 0 (a, b) = (v1, v2); pair 1 (a, b) = (v1 + v2, v1 - v2)
      const Eigen::Vector3d g1 = k == 0 ? ga : Eigen::Vector3d(ga + gb), g2 = k == 0 ? gb : Eigen::Vector3d(ga - gb);
      J_h->row(rows) << g1[0], g2[0], 0, g1[1], g2[1], 0, g1[2], g2[2];
      J_h->row(rows) *= dr_dg;
    }
    if (J_phi) (*J_phi)[rows] = -s.sqrt_w * s.f_ref / 2;
    if (J_c) J_c->row(rows) = dr_dg / s.image_scale * gc.transpose();
    ++rows;
  }
  return rows;
}

ProjectiveCorrection correct_projective(const Board& board, const Observations& obs, cv::Size image_size,
                                        const ProjectiveOptions& options) {
  if (!(std::isfinite(options.focal_weight) && options.focal_weight >= 0))
    throw InputError("projective correction: the focal weight must be a finite number >= 0");
  const std::string division = projective_correction_model();
  if (options.family != division && options.focal_weight > 0)
    throw InputError("projective correction: the focal-length regulariser J_FL needs the division family");
  if (options.family != division) {
    ProjectiveOptions o = options;
    o.family = division;
    o.terms = 0;
    return correct_with_family(board, obs, image_size, options, correct_projective(board, obs, image_size, o));
  }
  if (options.terms < 0 || options.terms > 3) throw InputError("projective correction: terms must be 0 (auto) or 1..3");
  if (options.terms > 0) return correct_with_terms(board, obs, image_size, options);
  // Automatic choice (BIC): J_k + k ln(N) s^2, s^2 = J_3 / (N - p_3) the noise variance
  // estimated with the most flexible family.
  // Each fit starts from the previous one (nested families).
  std::vector<ProjectiveCorrection> fits;
  for (int k = 1; k <= 3; ++k) {
    ProjectiveOptions o = options;
    o.terms = k;
    fits.push_back(correct_with_terms(board, obs, image_size, o, fits.empty() ? nullptr : &fits.back(), true));
  }
  const double N = fits.back().residual_count;
  const double p3 = 3 + 2 + 8.0 * obs.views.size() + (options.focal_weight > 0 ? 1 : 0);
  const double s2 = fits.back().stats.objective_after / std::max(1.0, N - p3);
  int best = 0;
  double best_bic = 0;
  double seconds = 0;
  for (int k = 0; k < 3; ++k) {
    seconds += fits[k].seconds;
    const double bic = fits[k].stats.objective_after + (k + 1) * std::log(N) * s2;
    if (k == 0 || bic < best_bic) { best = k; best_bic = bic; }
  }
  {  // the chosen fit, finished: tight tolerance and the NLopt check
    ProjectiveOptions o = options;
    o.terms = best + 1;
    ProjectiveCorrection finished = correct_with_terms(board, obs, image_size, o, &fits[best]);
    seconds += finished.seconds;
    finished.stats.iterations += fits[best].stats.iterations;
    fits[best] = std::move(finished);
  }
  fits[best].seconds = seconds;
  // before = at the start of the whole correction (the warm fits start from the previous one)
  fits[best].stats.objective_before = fits.front().stats.objective_before;
  fits[best].stats.cai_points = fits.front().stats.cai_points;
  return fits[best];
}

}  // namespace decal

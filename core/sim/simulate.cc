#include "core/sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <Eigen/Geometry>

#include "core/board_warp.h"
#include "core/error.h"
#include "core/sim/portable_random.h"

namespace decal {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMaxSpinDeg = 30.0;
constexpr double kMaxViewAngleDeg = 75.0;   // board normal vs ray to its centroid
constexpr double kMinFill = 0.30, kMaxFill = 0.55;  // bbox diagonal / image diagonal
constexpr double kEdgeSlack = 0.05;          // of the image size, beyond the margin
constexpr double kCentreJitter = 0.10;       // of the image size
constexpr int kPlacementIterations = 15;
constexpr double kMinOutFraction = 0.15, kMaxOutFraction = 0.5;  // of a partial view's bbox
constexpr double kMinPartialPresent = 0.30, kMinStoppedPresent = 0.50;
enum Stream : std::uint32_t {
  kTrainPoses = 1, kTestPoses = 2, kTrainNoise = 3, kTestNoise = 4, kOutliers = 5,
  kTrainPartial = 6, kTestPartial = 7
};

struct Placed {
  Pose pose;
  double tilt_deg;
  std::vector<cv::Point2d> ideal, distorted;
  std::vector<unsigned char> present;
};

// The camera as the pose drawing sees it: the classic pin-hole + mapping path (kept as it was,
// bit for bit) or the ray-based true lens.
struct SimulatedCamera {
  LensCamera cam;
  TrueLens lens;
  bool classic;
};

bool inside(const cv::Point2d& q, int w, int h, double margin) {
  return q.x >= margin && q.y >= margin && q.x <= w - 1 - margin && q.y <= h - 1 - margin;
}

Eigen::Matrix3d rotation_of(const cv::Vec3d& rvec) {
  const Eigen::Vector3d r(rvec[0], rvec[1], rvec[2]);
  const double a = r.norm();
  if (a == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

// Projects the board with rotation R and centroid at C. Classic: nullopt if any corner fails;
// else a corner the lens does not image is marked absent (distorted NaN).
std::optional<Placed> project_board(const SimulatedCamera& camera, const Board& board,
                                    const Eigen::Vector3d& centroid, const cv::Vec3d& rvec,
                                    const Eigen::Vector3d& C) {
  const LensCamera& cam = camera.cam;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d R = rotation_of(rvec);
  const Eigen::Vector3d t = C - R * centroid;
  Placed p;
  p.pose.rvec = rvec;
  p.pose.tvec = cv::Vec3d(t.x(), t.y(), t.z());
  p.tilt_deg = std::acos(std::clamp(R(2, 2), -1.0, 1.0)) / kDeg;
  for (const cv::Point3d& P : board.points) {
    const Eigen::Vector3d X = R * Eigen::Vector3d(P.x, P.y, P.z) + t;
    const auto qu = cam.ideal_pixel({X.x(), X.y(), X.z()});
    if (!camera.classic) {
      const auto qd = camera.lens.project({X.x(), X.y(), X.z()});
      p.ideal.push_back(qu ? *qu : cv::Point2d(kNaN, kNaN));
      p.distorted.push_back(qd ? *qd : cv::Point2d(kNaN, kNaN));
      p.present.push_back(qd.has_value());
      continue;
    }
    if (!qu) return std::nullopt;
    const auto qd = cam.distort(*qu);
    if (!qd) return std::nullopt;
    p.ideal.push_back(*qu);
    p.distorted.push_back(*qd);
    p.present.push_back(1);
  }
  return p;
}

// The unit ray through pixel t; nullopt where the lens does not image t.
std::optional<Eigen::Vector3d> ray_through(const SimulationSpec& spec, const SimulatedCamera& camera,
                                           const cv::Point2d& t) {
  if (!camera.classic) {
    const auto v = camera.lens.unproject(t);
    if (!v) return std::nullopt;
    return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }
  const auto qu = camera.cam.undistort(t);
  if (!qu) return std::nullopt;
  const double y = (qu->y - spec.principal_point.y) / spec.fy;
  const double x = (qu->x - spec.principal_point.x - spec.skew * y) / spec.fx;
  return Eigen::Vector3d(x, y, 1).normalized();
}

// The point of the segment pp -> e at incidence `limit` (rad) when e itself is beyond it.
cv::Point2d pull_in_to(const TrueLens& lens, double limit, const cv::Point2d& pp, const cv::Point2d& e) {
  TrueLens open = lens;
  open.max_incidence = kPi;
  auto beyond = [&](const cv::Point2d& q) {
    const auto v = open.unproject(q);
    return !v || std::atan2(std::hypot((*v)[0], (*v)[1]), (*v)[2]) > limit;
  };
  if (!beyond(e)) return e;
  double lo = 0, hi = 1;
  for (int i = 0; i < 50; ++i) {
    const double mid = (lo + hi) / 2;
    (beyond(pp + mid * (e - pp)) ? hi : lo) = mid;
  }
  return pp + lo * (e - pp);
}

// The present corners span at least 2 rows and 2 columns of the board.
bool spread(const std::vector<unsigned char>& present, int width) {
  int row = -1, col = -1;
  bool rows = false, cols = false;
  for (size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    const int r = static_cast<int>(i) / width, c = static_cast<int>(i) % width;
    if (row < 0) row = r, col = c;
    rows |= r != row;
    cols |= c != col;
  }
  return rows && cols;
}

// One draw of a pose aimed at image region (ax, ay) in {-1,0,1}^2; nullopt if rejected.
std::optional<Placed> draw_pose(const SimulationSpec& spec, const SimulatedCamera& cam,
                                PortableRandom& rng, int ax, int ay, bool partial) {
  const double W = spec.image_width, H = spec.image_height, m = spec.margin_px;
  // the physical board: the nominal one bowed by spec.board_warp
  Board board = spec.board;
  BoardWarp warp = BoardWarp::for_board(spec.board);
  warp.kx = spec.board_warp[0];
  warp.ky = spec.board_warp[1];
  for (auto& P : board.points) P = warp.apply(P);

  // Rotation R = Rot(axis (cos psi, sin psi, 0), tau) Rot_z(spin).
  const double tau = rng.uniform(spec.min_tilt_deg, spec.max_tilt_deg) * kDeg;
  const double psi = rng.uniform(0, 2 * kPi);
  const double spin = rng.uniform(-kMaxSpinDeg, kMaxSpinDeg) * kDeg;
  Eigen::Matrix3d R0 =
      (Eigen::AngleAxisd(tau, Eigen::Vector3d(std::cos(psi), std::sin(psi), 0)) *
       Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();

  // A partial view: its bbox sticks out of its region's edge(s) by a fraction `out` of its size.
  double out = 0;
  if (partial) {
    if (ax == 0 && ay == 0) {
      const int side = static_cast<int>(rng.index(4));
      (side < 2 ? ax : ay) = side % 2 ? 1 : -1;
    }
    out = rng.uniform(kMinOutFraction, kMaxOutFraction);
  }

  // Where the bounding box should go, and how big it should be.
  const double fill = rng.uniform(kMinFill, kMaxFill);
  const double target_diag = fill * std::hypot(W - 1, H - 1);
  auto edge_target = [&](int a, double size) {
    if (a < 0) return m + rng.uniform(0, kEdgeSlack * size);
    if (a > 0) return size - 1 - m - rng.uniform(0, kEdgeSlack * size);
    return (size - 1) / 2 + rng.uniform(-kCentreJitter, kCentreJitter) * size;
  };
  double tx = edge_target(ax, W), ty = edge_target(ay, H);
  if (spec.max_incidence_deg > 0 && (ax != 0 || ay != 0)) {  // reach the field stop, not further
    const cv::Point2d e = pull_in_to(cam.lens, cam.lens.max_incidence, spec.principal_point, {tx, ty});
    tx = e.x;
    ty = e.y;
  }

  // With a field stop (a lens near or past 90 degrees), a board aimed further off the axis than a
  // board facing the camera's axis can be seen is tilted about the ray to its target instead.
  if (!cam.classic && spec.max_incidence_deg > 0) {
    const auto r0 = ray_through(spec, cam, {tx, ty});
    if (r0 && std::acos(std::clamp(r0->z(), -1.0, 1.0)) > kMaxViewAngleDeg * kDeg)
      R0 = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), *r0).toRotationMatrix() * R0;
  }
  const Eigen::AngleAxisd aa(R0);
  const Eigen::Vector3d rv = aa.angle() * aa.axis();
  const cv::Vec3d rvec(rv.x(), rv.y(), rv.z());

  Eigen::Vector3d centroid(0, 0, 0);
  for (const cv::Point3d& P : board.points) centroid += Eigen::Vector3d(P.x, P.y, P.z);
  centroid /= board.points.size();
  double board_diag = 0;
  for (const cv::Point3d& P : board.points)
    board_diag = std::max(board_diag, (Eigen::Vector3d(P.x, P.y, P.z) - centroid).norm() * 2);

  // Iterate: centroid's pixel t and distance d so that the bbox lands on its targets.
  cv::Point2d t((W - 1) / 2 + ax * 0.3 * W, (H - 1) / 2 + ay * 0.3 * H);
  double d = spec.fx * board_diag / target_diag;
  std::optional<Placed> placed;
  Eigen::Vector3d ray;
  for (int it = 0; it < kPlacementIterations; ++it) {
    t.x = std::clamp(t.x, 0.0, W - 1);
    t.y = std::clamp(t.y, 0.0, H - 1);
    auto r = ray_through(spec, cam, t);
    if (!r && spec.max_incidence_deg > 0) {  // the centroid past the field stop: just inside it
      t = pull_in_to(cam.lens, 0.99 * cam.lens.max_incidence, spec.principal_point, t);
      r = ray_through(spec, cam, t);
    }
    if (!r) return std::nullopt;
    ray = *r;
    placed = project_board(cam, board, centroid, rvec, d * ray);
    if (!placed) return std::nullopt;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (size_t i = 0; i < placed->distorted.size(); ++i) {
      if (!placed->present[i]) continue;
      const cv::Point2d& q = placed->distorted[i];
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    }
    const double diag = std::hypot(x1 - x0, y1 - y0);
    if (!(diag > 0)) return std::nullopt;
    d *= diag / target_diag;
    auto shift = [out](int a, double lo, double hi, double target) {
      if (out == 0) return a < 0 ? target - lo : a > 0 ? target - hi : target - (lo + hi) / 2;
      const double stick = out * (hi - lo);
      return a < 0 ? target - (lo + stick) : a > 0 ? target - (hi - stick) : target - (lo + hi) / 2;
    };
    t.x += shift(ax, x0, x1, tx);
    t.y += shift(ay, y0, y1, ty);
  }
  if (!placed) return std::nullopt;
  if (cam.classic) {
    for (const cv::Point2d& q : placed->distorted)
      if (!inside(q, spec.image_width, spec.image_height, m)) return std::nullopt;
  } else {
    // imaged by the lens, then inside the image: a whole view has every imaged corner inside
    size_t imaged = 0, present = 0;
    for (size_t i = 0; i < placed->present.size(); ++i) {
      if (!placed->present[i]) continue;
      ++imaged;
      placed->present[i] = inside(placed->distorted[i], spec.image_width, spec.image_height, m);
      present += placed->present[i];
    }
    const size_t n = placed->present.size();
    if (!partial && (present < imaged || (spec.max_incidence_deg == 0 && imaged < n))) return std::nullopt;
    if (partial && present == n) return std::nullopt;
    const double need = partial ? kMinPartialPresent : imaged < n ? kMinStoppedPresent : 0;
    if (present < need * n || !spread(placed->present, spec.board.width)) return std::nullopt;
  }
  // Facing the camera, not grazing: normal R e_z against the ray to the centroid.
  const Eigen::Vector3d n = rotation_of(rvec).col(2);
  if (n.dot(ray) < std::cos(kMaxViewAngleDeg * kDeg)) return std::nullopt;
  return placed;
}

// Which of n views are drawn partly out of frame: round(F n) of them, by their own stream.
std::vector<bool> partial_views(const SimulationSpec& spec, int n, Stream stream) {
  std::vector<bool> partial(n, false);
  if (spec.partial_fraction <= 0) return partial;
  PortableRandom rng(spec.seed, stream);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(order[i], order[rng.index(i + 1)]);
  const int count = static_cast<int>(std::llround(spec.partial_fraction * n));
  for (int k = 0; k < count; ++k) partial[order[k]] = true;
  return partial;
}

std::vector<SimulatedView> draw_views(const SimulationSpec& spec, const SimulatedCamera& cam, int n,
                                      Stream stream, const std::string& prefix) {
  PortableRandom rng(spec.seed, stream);
  const std::vector<bool> partial =
      partial_views(spec, n, stream == kTrainPoses ? kTrainPartial : kTestPartial);
  std::vector<SimulatedView> views;
  std::vector<int> regions;
  for (int k = 0; k < n; ++k) {
    if (regions.empty()) {  // a new block of 9: every region once, shuffled (Fisher-Yates)
      for (int r = 0; r < 9; ++r) regions.push_back(r);
      for (int i = 8; i > 0; --i) std::swap(regions[i], regions[rng.index(i + 1)]);
    }
    const int region = regions.back();
    regions.pop_back();
    std::optional<Placed> p;
    for (int attempt = 0; attempt < kMaxPoseDraws && !p; ++attempt)
      p = draw_pose(spec, cam, rng, region % 3 - 1, region / 3 - 1, partial[k]);
    if (!p) {
      static const char* const kRegion[9] = {"top-left", "top", "top-right", "left", "centre",
                                             "right", "bottom-left", "bottom", "bottom-right"};
      throw NumericalError("simulate: no valid board pose for " + prefix + " view " +
                           std::to_string(k) + " (aimed at the " + kRegion[region] +
                           " of the image) after " + std::to_string(kMaxPoseDraws) +
                           " draws: the " + lens_name(spec.lens) +
                           (cam.classic ? " lens cannot image the whole board at a tilt of "
                                        : " lens cannot image enough of the board at a tilt of ") +
                           std::to_string(int(spec.min_tilt_deg)) + "-" +
                           std::to_string(int(spec.max_tilt_deg)) + " deg inside " +
                           std::to_string(spec.image_width) + "x" +
                           std::to_string(spec.image_height));
    }
    char name[32];
    std::snprintf(name, sizeof name, "%s-%03d.png", prefix.c_str(), k);
    SimulatedView v;
    v.name = name;
    v.cam_from_board = p->pose;
    v.tilt_deg = p->tilt_deg;
    v.ideal = std::move(p->ideal);
    v.distorted = std::move(p->distorted);
    v.present = std::move(p->present);
    v.observed = v.distorted;
    v.outlier.assign(v.distorted.size(), 0);
    views.push_back(std::move(v));
  }
  return views;
}

void add_noise(const SimulationSpec& spec, PortableRandom& rng, std::vector<SimulatedView>& views) {
  for (SimulatedView& v : views)
    for (size_t i = 0; i < v.observed.size(); ++i) {
      if (!v.present[i]) continue;
      cv::Point2d q;
      int tries = 0;
      do {
        if (++tries > kMaxPoseDraws)
          throw NumericalError("simulate: noise of " + std::to_string(spec.noise_px) +
                               " px keeps pushing corners out of the image");
        const double nx = rng.normal(), ny = rng.normal();
        q = v.distorted[i] + cv::Point2d(spec.noise_px * nx, spec.noise_px * ny);
      } while (!inside(q, spec.image_width, spec.image_height, 0));
      v.observed[i] = q;
    }
}

void add_outliers(const SimulationSpec& spec, std::vector<SimulatedView>& views) {
  PortableRandom rng(spec.seed, kOutliers);
  const size_t per_view = spec.board.points.size();
  std::vector<std::uint32_t> order;  // the present corners, view-major
  for (size_t i = 0; i < per_view * views.size(); ++i)
    if (views[i / per_view].present[i % per_view]) order.push_back(static_cast<std::uint32_t>(i));
  const size_t total = order.size();
  const size_t count = static_cast<size_t>(std::llround(spec.outlier_fraction * total));
  for (size_t k = 0; k < count; ++k) {  // partial Fisher-Yates: `count` distinct corners
    std::swap(order[k], order[k + rng.index(static_cast<std::uint32_t>(total - k))]);
    SimulatedView& v = views[order[k] / per_view];
    const size_t i = order[k] % per_view;
    int tries = 0;
    cv::Point2d q;
    do {
      if (++tries > kMaxPoseDraws)
        throw NumericalError("simulate: cannot move an outlier inside the image");
      const double len = rng.uniform(5, 50), dir = rng.uniform(0, 2 * kPi);
      q = v.observed[i] + cv::Point2d(len * std::cos(dir), len * std::sin(dir));
    } while (!inside(q, spec.image_width, spec.image_height, 0));
    v.observed[i] = q;
    v.outlier[i] = 1;
  }
}

void check_spec(const SimulationSpec& s) {
  auto fail = [](const std::string& what) { throw InputError("simulate: " + what); };
  auto finite_point = [](const cv::Point2d& p) { return std::isfinite(p.x) && std::isfinite(p.y); };
  if (!(s.fx > 0) || !std::isfinite(s.fx)) fail("fx must be a positive number of pixels");
  if (!(s.fy > 0) || !std::isfinite(s.fy)) fail("fy must be a positive number of pixels");
  if (!std::isfinite(s.skew) || std::abs(s.skew) >= s.fx) fail("skew must satisfy |skew| < fx");
  if (s.image_width < 2 || s.image_height < 2) fail("image size must be at least 2x2");
  if (!finite_point(s.principal_point) || !inside(s.principal_point, s.image_width, s.image_height, 0))
    fail("the principal point must be inside the image");
  if (!finite_point(s.distortion_centre) ||
      !inside(s.distortion_centre, s.image_width, s.image_height, 0))
    fail("the distortion centre must be inside the image");
  if (s.board.width < 2 || s.board.height < 2 ||
      s.board.points.size() != size_t(s.board.width) * s.board.height)
    fail("the board must have at least 2x2 corners");
  if (s.n_images < 1 || s.n_images > 10000) fail("the number of images must be in 1..10000");
  if (s.n_test_images < 0 || s.n_test_images > 10000)
    fail("the number of test images must be in 0..10000");
  if (!(s.noise_px >= 0) || !std::isfinite(s.noise_px)) fail("noise must be >= 0 px");
  if (!(s.outlier_fraction >= 0 && s.outlier_fraction <= 1))
    fail("the outlier fraction must be in [0, 1]");
  if (!(s.min_tilt_deg >= 0 && s.min_tilt_deg <= s.max_tilt_deg && s.max_tilt_deg <= 89))
    fail("the tilt range must satisfy 0 <= min <= max <= 89 deg");
  if (!(s.margin_px >= 0) || 2 * s.margin_px >= std::min(s.image_width, s.image_height) - 1)
    fail("the margin does not leave any image");
  const bool decentred = s.lens == Lens::DecentredFisheye;
  const bool kb = s.lens == Lens::KannalaBrandt || decentred, ds = s.lens == Lens::DoubleSphere;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(s.kb[i])) fail("the kannala-brandt coefficients must be finite");
  if (!kb && s.kb != cv::Vec4d(0, 0, 0, 0)) fail("kannala-brandt coefficients for a " + lens_name(s.lens) + " lens");
  if (kb && kb_max_theta(s.kb) < 20 * kDeg)
    fail("the kannala-brandt law stops growing before 20 deg off the axis");
  if (!(s.ds_xi >= -1 && s.ds_xi <= 1) || !(s.ds_alpha >= 0 && s.ds_alpha <= 1))
    fail("the double-sphere parameters must satisfy -1 <= xi <= 1, 0 <= alpha <= 1");
  if (!ds && (s.ds_xi != 0 || s.ds_alpha != 0.5)) fail("double-sphere parameters for a " + lens_name(s.lens) + " lens");
  if ((kb || ds) && s.distortion_centre != s.principal_point)
    fail("a " + lens_name(s.lens) + " lens is centred on the principal point (no distortion centre)");
  if (!(std::abs(s.tangential[0]) <= 0.1 && std::abs(s.tangential[1]) <= 0.1))
    fail("the tangential coefficients must be in [-0.1, 0.1]");
  if (!decentred && (s.decentring != cv::Vec2d(0, 0) || s.thin_prism != cv::Vec4d(0, 0, 0, 0)))
    fail("decentring and thin-prism coefficients for a " + lens_name(s.lens) + " lens");
  for (double v : {s.decentring[0], s.decentring[1], s.thin_prism[0], s.thin_prism[1], s.thin_prism[2], s.thin_prism[3]})
    if (!(std::abs(v) <= 0.1)) fail("the decentring and thin-prism coefficients must be in [-0.1, 0.1]");
  if (!(s.max_incidence_deg == 0 || (s.max_incidence_deg >= 1 && s.max_incidence_deg <= 180)))
    fail("the maximum incidence must be in 1..180 deg");
  if (!(s.partial_fraction >= 0 && s.partial_fraction <= 1)) fail("the partial fraction must be in [0, 1]");
}

}  // namespace

cv::Matx33d SimulationSpec::K() const {
  return {fx, skew, principal_point.x, 0, fy, principal_point.y, 0, 0, 1};
}

LensCamera SimulationSpec::camera() const {
  LensCamera c;
  c.lens = lens;
  c.K = K();
  c.centre = distortion_centre;
  return c;
}

TrueLens SimulationSpec::true_lens() const {
  TrueLens t;
  t.lens = lens;
  t.fx = fx, t.fy = fy, t.cx = principal_point.x, t.cy = principal_point.y, t.skew = skew;
  t.centre = distortion_centre;
  t.kb = kb;
  t.xi = ds_xi, t.alpha = ds_alpha;
  t.tangential = tangential;
  t.decentring = decentring;
  t.thin_prism = thin_prism;
  if (max_incidence_deg > 0) t.max_incidence = max_incidence_deg * kDeg;
  return t;
}

bool SimulationSpec::classic() const {
  return is_mapping_lens(lens) && tangential == cv::Vec2d(0, 0) && max_incidence_deg == 0 &&
         partial_fraction == 0;
}

bool SimulatedView::complete() const {
  for (unsigned char p : present)
    if (!p) return false;
  return true;
}

SimulationSpec default_spec(Lens lens, double fx, int width, int height, const Board& board) {
  SimulationSpec s;
  s.lens = lens;
  s.fx = s.fy = fx;
  s.image_width = width;
  s.image_height = height;
  s.principal_point = s.distortion_centre = image_centre({width, height});
  s.board = board;
  return s;
}

void check_simulation_spec(const SimulationSpec& spec) { check_spec(spec); }

Simulation simulate(const SimulationSpec& spec) {
  check_spec(spec);
  const SimulatedCamera cam{spec.camera(), spec.true_lens(), spec.classic()};
  Simulation sim;
  sim.spec = spec;
  sim.train = draw_views(spec, cam, spec.n_images, kTrainPoses, "train");
  sim.test = draw_views(spec, cam, spec.n_test_images, kTestPoses, "test");
  PortableRandom train_noise(spec.seed, kTrainNoise), test_noise(spec.seed, kTestNoise);
  add_noise(spec, train_noise, sim.train);
  add_noise(spec, test_noise, sim.test);
  add_outliers(spec, sim.train);
  return sim;
}

Observations observations_of(const std::vector<SimulatedView>& views, const Board& board) {
  Observations obs;
  obs.width = board.width;
  obs.height = board.height;
  for (const SimulatedView& v : views) {
    View view;
    view.name = v.name;
    view.points = v.observed;
    view.weights.assign(v.observed.size(), 1.0);
    for (size_t i = 0; i < v.present.size(); ++i)
      if (!v.present[i]) view.weights[i] = 0;
    obs.views.push_back(std::move(view));
  }
  return obs;
}

}  // namespace decal

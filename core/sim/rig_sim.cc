#include "core/sim/rig_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/core/persistence.hpp>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/sim/portable_random.h"

namespace decal {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMaxSpinDeg = 30.0;
constexpr double kMaxViewAngleDeg = 75.0;
constexpr double kMinFill = 0.30, kMaxFill = 0.55;
constexpr double kMinPartialPresent = 0.30;
constexpr int kDistanceIterations = 8;
constexpr int kRegionDraws = 200;
enum Stream : std::uint32_t { kPoses = 11, kNoise = 12, kPartial = 13 };

using Rt = Eigen::Isometry3d;

Rt rt_of(const Pose& p) {
  const Eigen::Vector3d r(p.rvec[0], p.rvec[1], p.rvec[2]);
  Rt T = Rt::Identity();
  if (r.norm() > 0) T.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.tvec[0], p.tvec[1], p.tvec[2]);
  return T;
}

Pose pose_of(const Rt& T) {
  const Eigen::AngleAxisd aa(T.rotation());
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  Pose p;
  p.rvec = cv::Vec3d(r.x(), r.y(), r.z());
  p.tvec = cv::Vec3d(T.translation().x(), T.translation().y(), T.translation().z());
  return p;
}

bool inside(const cv::Point2d& q, const SimulationSpec& s, double margin) {
  return q.x >= margin && q.y >= margin && q.x <= s.image_width - 1 - margin && q.y <= s.image_height - 1 - margin;
}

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

// ---- the spec file ----

std::vector<double> numbers(const std::string& text, size_t n, const std::string& where, const std::string& key) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(x)) throw InputError(where + key + "='" + text + "': not a number list");
    v.push_back(x);
  }
  if (v.size() != n)
    throw InputError(where + key + "='" + text + "': expected " + std::to_string(n) + " comma-separated numbers");
  return v;
}

RigSimCamera parse_camera(std::istringstream& line, const Board& board, const std::string& path, int lineno, bool first) {
  const std::string where = path + ":" + std::to_string(lineno) + ": ";
  std::vector<std::pair<std::string, std::string>> kv;
  std::string tok;
  while (line >> tok) {
    const size_t eq = tok.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError(where + "'" + tok + "': expected KEY=VALUE");
    kv.emplace_back(tok.substr(0, eq), tok.substr(eq + 1));
  }
  auto get = [&](const std::string& key) -> std::optional<std::string> {
    std::optional<std::string> v;
    for (const auto& [k, x] : kv)
      if (k == key) {
        if (v) throw InputError(where + key + " given twice");
        v = x;
      }
    return v;
  };
  static const char* const kKeys[] = {"lens", "fx", "fy", "image-size", "principal-point", "skew", "distortion-center",
                                      "kb", "ds", "tangential", "max-incidence-deg", "rvec-deg", "tvec"};
  for (const auto& [k, x] : kv)
    if (std::find(std::begin(kKeys), std::end(kKeys), k) == std::end(kKeys))
      throw InputError(where + "unknown key '" + k + "'");
  const auto lens_text = get("lens"), fx = get("fx"), size = get("image-size");
  if (!lens_text || !fx || !size) throw InputError(where + "a camera needs lens=, fx= and image-size=");
  const auto lens = lens_from_name(*lens_text);
  if (!lens) throw InputError(where + "lens='" + *lens_text + "' is not a lens of decal simulate --lens");
  int w = 0, h = 0;
  char rest = 0;
  if (std::sscanf(size->c_str(), "%dx%d%c", &w, &h, &rest) != 2 || w < 2 || h < 2)
    throw InputError(where + "image-size='" + *size + "': expected WxH");
  RigSimCamera cam;
  SimulationSpec& s = cam.lens;
  s = default_spec(*lens, numbers(*fx, 1, where, "fx")[0], w, h, board);
  if (const auto v = get("fy")) s.fy = numbers(*v, 1, where, "fy")[0];
  if (const auto v = get("principal-point")) {
    const auto p = numbers(*v, 2, where, "principal-point");
    s.principal_point = s.distortion_centre = {p[0], p[1]};
  }
  if (const auto v = get("distortion-center")) {
    const auto p = numbers(*v, 2, where, "distortion-center");
    s.distortion_centre = {p[0], p[1]};
  }
  if (const auto v = get("skew")) s.skew = numbers(*v, 1, where, "skew")[0];
  if (const auto v = get("kb")) {
    const auto k = numbers(*v, 4, where, "kb");
    s.kb = cv::Vec4d(k[0], k[1], k[2], k[3]);
  }
  if (const auto v = get("ds")) {
    const auto d = numbers(*v, 2, where, "ds");
    s.ds_xi = d[0], s.ds_alpha = d[1];
  } else if (*lens == Lens::DoubleSphere) {
    throw InputError(where + "lens=double-sphere needs ds=XI,ALPHA");
  }
  if (const auto v = get("tangential")) {
    const auto p = numbers(*v, 2, where, "tangential");
    s.tangential = cv::Vec2d(p[0], p[1]);
  }
  if (const auto v = get("max-incidence-deg")) s.max_incidence_deg = numbers(*v, 1, where, "max-incidence-deg")[0];
  const auto rv = get("rvec-deg"), tv = get("tvec");
  if (first && (rv || tv)) throw InputError(where + "camera 0 is the reference: no rvec-deg= or tvec=");
  if (rv) {
    const auto r = numbers(*rv, 3, where, "rvec-deg");
    cam.cam_from_ref.rvec = cv::Vec3d(r[0], r[1], r[2]) * kDeg;
  }
  if (tv) {
    const auto t = numbers(*tv, 3, where, "tvec");
    cam.cam_from_ref.tvec = cv::Vec3d(t[0], t[1], t[2]);
  }
  // The single-camera simulator's checks of the lens, K and image (one view, no test views).
  SimulationSpec probe = s;
  probe.n_images = 1;
  probe.n_test_images = 0;
  try {
    check_simulation_spec(probe);
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  }
  return cam;
}

// ---- the draws ----

struct PlacedCamera {  // a rig camera as the draws see it
  TrueLens lens;
  Rt cam_from_ref;
  const SimulationSpec* spec;
};

// Board seen by camera `cam` with board-to-reference pose ref_from_board.
RigSimView view_of(const PlacedCamera& cam, int index, const Board& board, const Rt& ref_from_board, double margin) {
  RigSimView v;
  v.camera = index;
  const Rt cb = cam.cam_from_ref * ref_from_board;
  for (const cv::Point3d& P : board.points) {
    const Eigen::Vector3d X = cb * Eigen::Vector3d(P.x, P.y, P.z);
    const auto q = cam.lens.project({X.x(), X.y(), X.z()});
    v.distorted.push_back(q ? *q : cv::Point2d(NAN, NAN));
    v.present.push_back(q && inside(*q, *cam.spec, margin));
  }
  return v;
}

// The board's normal against the ray to its centroid, in camera `cam`.
bool faces(const PlacedCamera& cam, const Rt& ref_from_board, const Eigen::Vector3d& centroid) {
  const Rt cb = cam.cam_from_ref * ref_from_board;
  const Eigen::Vector3d c = cb * centroid, n = cb.linear().col(2);
  return n.dot(c.normalized()) >= std::cos(kMaxViewAngleDeg * kDeg);
}

std::optional<RigSimFrame> draw_frame(const RigSimSpec& spec, const std::vector<PlacedCamera>& cams,
                                      const std::vector<int>& link, int primary, PortableRandom& rng, int ax, int ay,
                                      bool partial) {
  const PlacedCamera& P = cams[primary];
  const SimulationSpec& s = *P.spec;
  const double W = s.image_width, H = s.image_height;
  if (partial && ax == 0 && ay == 0) {
    const int side = static_cast<int>(rng.index(4));
    (side < 2 ? ax : ay) = side % 2 ? 1 : -1;
  }
  const double tau = rng.uniform(spec.min_tilt_deg, spec.max_tilt_deg) * kDeg;
  const double psi = rng.uniform(0, 2 * kPi);
  const double spin = rng.uniform(-kMaxSpinDeg, kMaxSpinDeg) * kDeg;
  const double fill = rng.uniform(kMinFill, kMaxFill);
  // Target pixel of the centroid: a region of the image, or its edge for a partial frame.
  const double reach = partial ? 0.5 : rng.uniform(0.12, 0.32);
  const cv::Point2d target((W - 1) / 2 + ax * reach * W + rng.uniform(-0.05, 0.05) * W,
                           (H - 1) / 2 + ay * reach * H + rng.uniform(-0.05, 0.05) * H);
  const auto ray = P.lens.unproject(target);
  if (!ray) return std::nullopt;
  const Eigen::Vector3d u = Eigen::Vector3d((*ray)[0], (*ray)[1], (*ray)[2]).normalized();
  const Eigen::Matrix3d R = (Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u) *
                             Eigen::AngleAxisd(tau, Eigen::Vector3d(std::cos(psi), std::sin(psi), 0)) *
                             Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  Eigen::Vector3d centroid(0, 0, 0);
  for (const cv::Point3d& p : spec.board.points) centroid += Eigen::Vector3d(p.x, p.y, p.z);
  centroid /= static_cast<double>(spec.board.points.size());
  double board_diag = 0;
  for (const cv::Point3d& p : spec.board.points)
    board_diag = std::max(board_diag, 2 * (Eigen::Vector3d(p.x, p.y, p.z) - centroid).norm());
  const double target_diag = fill * std::hypot(W - 1, H - 1);
  double d = s.fx * board_diag / target_diag;
  Rt cam_from_board = Rt::Identity();
  cam_from_board.linear() = R;
  for (int it = 0; it < kDistanceIterations; ++it) {  // the distance at which the image has that size
    cam_from_board.translation() = d * u - R * centroid;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const cv::Point3d& p : spec.board.points) {
      const Eigen::Vector3d X = cam_from_board * Eigen::Vector3d(p.x, p.y, p.z);
      const auto q = P.lens.project({X.x(), X.y(), X.z()});
      if (!q) continue;
      x0 = std::min(x0, q->x), x1 = std::max(x1, q->x), y0 = std::min(y0, q->y), y1 = std::max(y1, q->y);
    }
    const double diag = std::hypot(x1 - x0, y1 - y0);
    if (!(diag > 0)) return std::nullopt;
    d *= std::clamp(diag / target_diag, 0.5, 2.0);
  }
  cam_from_board.translation() = d * u - R * centroid;
  const Rt ref_from_board = P.cam_from_ref.inverse() * cam_from_board;

  RigSimFrame frame;
  frame.ref_from_board = pose_of(ref_from_board);
  const size_t n = spec.board.points.size();
  bool some_cut = false;
  for (int c : link) {
    if (!faces(cams[c], ref_from_board, centroid)) return std::nullopt;
    RigSimView v = view_of(cams[c], c, spec.board, ref_from_board, spec.margin_px);
    const size_t present = static_cast<size_t>(std::count(v.present.begin(), v.present.end(), 1));
    if (!partial && present < n) return std::nullopt;
    if (partial && (present < kMinPartialPresent * n || !spread(v.present, spec.board.width))) return std::nullopt;
    some_cut |= present < n;
    frame.views.push_back(std::move(v));
  }
  if (partial && !some_cut) return std::nullopt;
  return frame;
}

void check_links(const RigSimSpec& spec, const std::vector<std::vector<int>>& links) {
  const int nc = static_cast<int>(spec.cameras.size());
  std::vector<bool> in_link(nc, false);
  for (const auto& l : links) {
    if (l.empty()) throw InputError("simulate: a link names no camera");
    for (size_t i = 0; i < l.size(); ++i) {
      if (l[i] < 0 || l[i] >= nc)
        throw InputError("simulate: link camera " + std::to_string(l[i]) + ": the cameras are 0.." + std::to_string(nc - 1));
      if (std::count(l.begin(), l.end(), l[i]) > 1) throw InputError("simulate: a link names camera " + std::to_string(l[i]) + " twice");
      in_link[l[i]] = true;
    }
  }
  // Joined to camera 0 by a chain of links with two or more cameras.
  std::vector<bool> joined(nc, false);
  joined[0] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& l : links) {
      if (l.size() < 2) continue;
      const bool any = std::any_of(l.begin(), l.end(), [&](int c) { return joined[c]; });
      for (int c : l)
        if (any && !joined[c]) joined[c] = grew = true;
    }
  }
  for (int c = 0; c < nc; ++c) {
    if (!in_link[c]) throw InputError("simulate: camera " + std::to_string(c) + " is in no link (it would see no frame)");
    if (!joined[c]) throw InputError("simulate: no chain of links joins camera " + std::to_string(c) + " to camera 0");
  }
}

}  // namespace

RigSimSpec read_rig_spec(const std::string& path, const Board& board) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the rig spec");
  RigSimSpec spec;
  spec.board = board;
  std::string text;
  int lineno = 0;
  while (std::getline(in, text)) {
    ++lineno;
    const size_t hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::istringstream line(text);
    std::string word;
    if (!(line >> word)) continue;
    if (word == "camera") {
      if (spec.cameras.size() >= static_cast<size_t>(kMaxRigCameras))
        throw InputError(path, lineno, "more than " + std::to_string(kMaxRigCameras) + " cameras");
      spec.cameras.push_back(parse_camera(line, board, path, lineno, spec.cameras.empty()));
    } else if (word == "link") {
      std::string list, extra;
      line >> list;
      if (list.empty() || (line >> extra)) throw InputError(path, lineno, "expected 'link C,C,...'");
      std::vector<int> l;
      for (double c : numbers(list, static_cast<size_t>(std::count(list.begin(), list.end(), ',') + 1),
                              path + ":" + std::to_string(lineno) + ": ", "link")) {
        if (c != std::floor(c) || c < 0 || c >= kMaxRigCameras)
          throw InputError(path, lineno, "link: camera '" + list + "' is not a camera index 0.." + std::to_string(kMaxRigCameras - 1));
        l.push_back(static_cast<int>(c));
      }
      spec.links.push_back(l);
    } else {
      throw InputError(path, lineno, "'" + word + "': expected 'camera' or 'link'");
    }
  }
  if (spec.cameras.size() < 2) throw InputError(path, 0, "a rig spec needs 2 to 4 'camera' lines");
  try {
    if (!spec.links.empty()) check_links(spec, spec.links);
  } catch (const InputError& e) {
    throw InputError(path, 0, std::string(e.what()).substr(std::string("simulate: ").size()));
  }
  return spec;
}

RigSimulation simulate_rig(const RigSimSpec& spec) {
  const int nc = static_cast<int>(spec.cameras.size());
  if (nc < 2 || nc > kMaxRigCameras) throw InputError("simulate: a rig has 2 to 4 cameras");
  if (spec.n_frames < 1 || spec.n_frames > 9999) throw InputError("simulate: the number of frames must be in 1..9999");
  if (!(spec.noise_px >= 0) || !std::isfinite(spec.noise_px)) throw InputError("simulate: noise must be >= 0 px");
  if (!(spec.partial_fraction >= 0 && spec.partial_fraction <= 1)) throw InputError("simulate: the partial fraction must be in [0, 1]");
  if (!(spec.min_tilt_deg >= 0 && spec.min_tilt_deg <= spec.max_tilt_deg && spec.max_tilt_deg <= 89))
    throw InputError("simulate: the tilt range must satisfy 0 <= min <= max <= 89 deg");
  std::vector<std::vector<int>> links = spec.links;
  if (links.empty()) {
    links.emplace_back();
    for (int c = 0; c < nc; ++c) links.back().push_back(c);
  }
  for (auto& l : links) std::sort(l.begin(), l.end());
  check_links(spec, links);
  std::vector<PlacedCamera> cams;
  for (const RigSimCamera& c : spec.cameras) cams.push_back({c.lens.true_lens(), rt_of(c.cam_from_ref), &c.lens});

  // Which frames are partial: round(F n), by their own stream.
  std::vector<bool> partial(spec.n_frames, false);
  {
    PortableRandom rng(spec.seed, kPartial);
    std::vector<int> order(spec.n_frames);
    for (int i = 0; i < spec.n_frames; ++i) order[i] = i;
    for (int i = spec.n_frames - 1; i > 0; --i) std::swap(order[i], order[rng.index(i + 1)]);
    const int count = static_cast<int>(std::llround(spec.partial_fraction * spec.n_frames));
    for (int k = 0; k < count; ++k) partial[order[k]] = true;
  }

  RigSimulation sim;
  sim.spec = spec;
  PortableRandom rng(spec.seed, kPoses);
  std::vector<std::vector<int>> regions(nc);
  std::vector<int> turn(links.size(), 0);
  for (int k = 0; k < spec.n_frames; ++k) {
    const size_t li = static_cast<size_t>(k) % links.size();
    const std::vector<int>& link = links[li];
    const int primary = link[turn[li]++ % link.size()];
    auto& reg = regions[primary];
    if (reg.empty()) {
      for (int r = 0; r < 9; ++r) reg.push_back(r);
      for (int i = 8; i > 0; --i) std::swap(reg[i], reg[rng.index(i + 1)]);
    }
    const int region = reg.back();
    reg.pop_back();
    std::optional<RigSimFrame> f;
    // The region's draws first; where the link's cameras do not share that part of the
    // primary's image, any region.
    for (int attempt = 0; attempt < kMaxPoseDraws && !f; ++attempt) {
      const int r = attempt < kRegionDraws ? region : static_cast<int>(rng.index(9));
      f = draw_frame(spec, cams, link, primary, rng, r % 3 - 1, r / 3 - 1, partial[k]);
    }
    if (!f)
      throw NumericalError("simulate: no valid board pose for frame " + std::to_string(k + 1) + " (cameras" +
                           [&] { std::string s; for (int c : link) s += " " + std::to_string(c); return s; }() +
                           ", aimed from camera " + std::to_string(primary) + ") after " +
                           std::to_string(kMaxPoseDraws) + " draws: the cameras do not see the board together");
    char id[16];
    std::snprintf(id, sizeof id, "%04d", k + 1);
    f->id = id;
    for (RigSimView& v : f->views) v.name = "cam" + std::to_string(v.camera) + "-" + f->id + ".png";
    sim.frames.push_back(std::move(*f));
  }

  PortableRandom noise(spec.seed, kNoise);
  for (RigSimFrame& f : sim.frames)
    for (RigSimView& v : f.views) {
      const SimulationSpec& s = spec.cameras[v.camera].lens;
      v.observed = v.distorted;
      for (size_t i = 0; i < v.observed.size(); ++i) {
        if (!v.present[i]) continue;
        cv::Point2d q;
        int tries = 0;
        do {
          if (++tries > kMaxPoseDraws) throw NumericalError("simulate: the noise keeps pushing corners out of the image");
          const double nx = noise.normal(), ny = noise.normal();
          q = v.distorted[i] + cv::Point2d(spec.noise_px * nx, spec.noise_px * ny);
        } while (!inside(q, s, 0));
        v.observed[i] = q;
      }
    }
  return sim;
}

Observations rig_observations(const RigSimulation& sim) {
  Observations obs;
  obs.width = sim.spec.board.width;
  obs.height = sim.spec.board.height;
  for (const RigSimFrame& f : sim.frames)
    for (const RigSimView& v : f.views) {
      View view;
      view.name = v.name;
      view.points = v.observed;
      view.weights.assign(v.observed.size(), 1.0);
      for (size_t i = 0; i < v.present.size(); ++i)
        if (!v.present[i]) view.weights[i] = 0, view.points[i] = cv::Point2d(0, 0);
      obs.views.push_back(std::move(view));
    }
  return obs;
}

namespace {

cv::Mat row(const cv::Vec3d& v) { return cv::Mat(v).reshape(1, 1).clone(); }

std::string format_rig_truth(const RigSimulation& sim, const std::string& generator) {
  const RigSimSpec& sp = sim.spec;
  cv::FileStorage fs("rig-truth.yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "generator" << generator << "seed" << std::to_string(sp.seed);
  fs << "board_width" << sp.board.width << "board_height" << sp.board.height << "square_size" << sp.board.spacing
     << "length_unit" << sp.board.unit;
  fs << "noise_px" << sp.noise_px << "partial_fraction" << sp.partial_fraction << "min_tilt_deg" << sp.min_tilt_deg
     << "max_tilt_deg" << sp.max_tilt_deg << "margin_px" << sp.margin_px;
  fs << "cameras" << "[";
  for (size_t c = 0; c < sp.cameras.size(); ++c) {
    const SimulationSpec& s = sp.cameras[c].lens;
    fs << "{" << "name" << "cam" + std::to_string(c) << "lens" << lens_name(s.lens) << "image_width" << s.image_width
       << "image_height" << s.image_height << "fx" << s.fx << "fy" << s.fy << "cx" << s.principal_point.x << "cy"
       << s.principal_point.y << "skew" << s.skew << "camera_matrix" << cv::Mat(s.K())
       << "distortion_center" << cv::Mat(cv::Vec2d(s.distortion_centre.x, s.distortion_centre.y)).reshape(1, 1)
       << "kb_coefficients" << cv::Mat(s.kb).reshape(1, 1) << "double_sphere"
       << cv::Mat(cv::Vec2d(s.ds_xi, s.ds_alpha)).reshape(1, 1) << "tangential" << cv::Mat(s.tangential).reshape(1, 1)
       << "max_incidence_deg" << s.max_incidence_deg << "rvec" << row(sp.cameras[c].cam_from_ref.rvec) << "tvec"
       << row(sp.cameras[c].cam_from_ref.tvec) << "}";
  }
  fs << "]";
  fs << "frames" << "[";
  for (const RigSimFrame& f : sim.frames) {
    std::vector<int> cams, present;
    for (const RigSimView& v : f.views) {
      cams.push_back(v.camera);
      present.push_back(static_cast<int>(std::count(v.present.begin(), v.present.end(), 1)));
    }
    fs << "{" << "id" << f.id << "rvec" << row(f.ref_from_board.rvec) << "tvec" << row(f.ref_from_board.tvec)
       << "cameras" << cams << "present" << present << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

}  // namespace

void write_rig_simulation(const std::string& dir, const RigSimulation& sim, const std::string& generator) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(dir, 0, "cannot create the output directory" + (ec ? ": " + ec.message() : ""));
  std::optional<OutputTransaction> own;
  if (!OutputTransaction::current()) own.emplace();
  const std::filesystem::path d(dir);
  write_corners_vnl((d / "corners.vnl").string(), rig_observations(sim),
                    "generated by: " + generator + "\nrig frames camC-NNNN.png (noise applied; truth in rig-truth.yaml)");
  write_file_atomic((d / "rig-truth.yaml").string(), format_rig_truth(sim, generator));
  if (own) own->commit();
}

RigTruth read_rig_truth(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path, 0, "rig truth: cannot open");
  } catch (const cv::Exception&) {
    throw InputError(path, 0, "rig truth: not an OpenCV YAML file");
  }
  auto pose = [&](const cv::FileNode& n) {
    cv::Mat r, t;
    n["rvec"] >> r;
    n["tvec"] >> t;
    if (r.total() != 3 || t.total() != 3 || r.type() != CV_64F || t.type() != CV_64F)
      throw InputError(path, 0, "rig truth: a pose without rvec, tvec of 3 doubles");
    Pose p;
    p.rvec = cv::Vec3d(r.ptr<double>());
    p.tvec = cv::Vec3d(t.ptr<double>());
    return p;
  };
  RigTruth t;
  const cv::FileNode cams = fs["cameras"], frames = fs["frames"];
  if (!cams.isSeq() || !frames.isSeq()) throw InputError(path, 0, "rig truth: missing 'cameras' or 'frames'");
  for (const auto& c : cams) {
    t.cam_from_ref.push_back(pose(c));
    t.image_sizes.emplace_back(static_cast<int>(c["image_width"]), static_cast<int>(c["image_height"]));
  }
  for (const auto& f : frames) {
    t.frame_ids.push_back(static_cast<std::string>(f["id"]));
    t.ref_from_board.push_back(pose(f));
  }
  return t;
}

}  // namespace decal

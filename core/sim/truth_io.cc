#include "core/sim/truth_io.h"

#include <cstdlib>
#include <filesystem>

#include <opencv2/core/persistence.hpp>

#include "core/io/atomic_file.h"
#include "core/error.h"

namespace decal {

namespace {

cv::Mat points_mat(const std::vector<cv::Point2d>& p) {
  cv::Mat m(static_cast<int>(p.size()), 2, CV_64F);
  for (int i = 0; i < m.rows; ++i) m.at<double>(i, 0) = p[i].x, m.at<double>(i, 1) = p[i].y;
  return m;
}

void write_views(cv::FileStorage& fs, const std::string& key, const std::vector<SimulatedView>& views) {
  fs << key << "[";
  for (const SimulatedView& v : views) {
    cv::Mat outl(static_cast<int>(v.outlier.size()), 1, CV_32S);
    for (int i = 0; i < outl.rows; ++i) outl.at<int>(i) = v.outlier[i];
    fs << "{"
       << "name" << v.name << "rvec" << cv::Mat(v.cam_from_board.rvec).reshape(1, 1)
       << "tvec" << cv::Mat(v.cam_from_board.tvec).reshape(1, 1) << "tilt_deg" << v.tilt_deg
       << "ideal_px" << points_mat(v.ideal) << "distorted_px" << points_mat(v.distorted)
       << "outliers" << outl;
    if (!v.complete()) {
      cv::Mat pres(static_cast<int>(v.present.size()), 1, CV_32S);
      for (int i = 0; i < pres.rows; ++i) pres.at<int>(i) = v.present[i];
      fs << "present" << pres;
    }
    fs << "}";
  }
  fs << "]";
}

struct Reader {
  const std::string& path;
  const cv::FileNode root;

  cv::FileNode node(const cv::FileNode& parent, const std::string& key) const {
    cv::FileNode n = parent[key];
    if (n.empty()) throw InputError(path, 0, "truth: missing key '" + key + "'");
    return n;
  }
  double real(const cv::FileNode& parent, const std::string& key) const {
    cv::FileNode n = node(parent, key);
    if (!n.isReal() && !n.isInt()) throw InputError(path, 0, "truth: '" + key + "' is not a number");
    return static_cast<double>(n);
  }
  int integer(const cv::FileNode& parent, const std::string& key) const {
    cv::FileNode n = node(parent, key);
    if (!n.isInt()) throw InputError(path, 0, "truth: '" + key + "' is not an integer");
    return static_cast<int>(n);
  }
  std::string text(const cv::FileNode& parent, const std::string& key) const {
    cv::FileNode n = node(parent, key);
    if (!n.isString()) throw InputError(path, 0, "truth: '" + key + "' is not a string");
    return static_cast<std::string>(n);
  }
  std::vector<double> list(const cv::FileNode& parent, const std::string& key, size_t n) const {
    std::vector<double> v;
    node(parent, key) >> v;
    if (v.size() != n)
      throw InputError(path, 0, "truth: '" + key + "' must have " + std::to_string(n) + " numbers");
    return v;
  }
  cv::Mat mat(const cv::FileNode& parent, const std::string& key, int rows, int cols) const {
    cv::Mat m;
    node(parent, key) >> m;
    if (m.rows != rows || m.cols != cols)
      throw InputError(path, 0, "truth: '" + key + "' must be " + std::to_string(rows) + "x" +
                                    std::to_string(cols));
    cv::Mat d;
    m.convertTo(d, CV_64F);
    return d;
  }
  std::vector<cv::Point2d> points(const cv::FileNode& parent, const std::string& key, int n) const {
    const cv::Mat m = mat(parent, key, n, 2);
    std::vector<cv::Point2d> p(n);
    for (int i = 0; i < n; ++i) p[i] = {m.at<double>(i, 0), m.at<double>(i, 1)};
    return p;
  }
  std::vector<SimulatedView> views(const std::string& key, int n) const {
    cv::FileNode seq = node(root, key);
    if (!seq.isSeq()) throw InputError(path, 0, "truth: '" + key + "' is not a sequence");
    std::vector<SimulatedView> out;
    for (cv::FileNodeIterator it = seq.begin(); it != seq.end(); ++it) {
      const cv::FileNode v = *it;
      SimulatedView s;
      s.name = text(v, "name");
      const cv::Mat r = mat(v, "rvec", 1, 3), t = mat(v, "tvec", 1, 3);
      s.cam_from_board.rvec = {r.at<double>(0), r.at<double>(1), r.at<double>(2)};
      s.cam_from_board.tvec = {t.at<double>(0), t.at<double>(1), t.at<double>(2)};
      s.tilt_deg = real(v, "tilt_deg");
      s.ideal = points(v, "ideal_px", n);
      s.distorted = points(v, "distorted_px", n);
      const cv::Mat o = mat(v, "outliers", n, 1);
      for (int i = 0; i < n; ++i) s.outlier.push_back(o.at<double>(i) != 0);
      s.present.assign(n, 1);
      if (!v["present"].empty()) {
        const cv::Mat p = mat(v, "present", n, 1);
        for (int i = 0; i < n; ++i) s.present[i] = p.at<double>(i) != 0;
      }
      out.push_back(std::move(s));
    }
    return out;
  }
};

}  // namespace

std::string format_truth_yaml(const Simulation& sim, const std::string& generator) {
  const SimulationSpec& s = sim.spec;
  cv::FileStorage fs("truth.yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "generator" << generator << "seed" << std::to_string(s.seed) << "lens" << lens_name(s.lens)
     << "image_width" << s.image_width << "image_height" << s.image_height << "fx" << s.fx << "fy"
     << s.fy << "cx" << s.principal_point.x << "cy" << s.principal_point.y << "skew" << s.skew
     << "camera_matrix" << cv::Mat(s.K())
     << "distortion_center" << (cv::Mat_<double>(1, 2) << s.distortion_centre.x, s.distortion_centre.y)
     << "board_width" << s.board.width << "board_height" << s.board.height << "square_size"
     << s.board.spacing << "length_unit" << s.board.unit;
  cv::Mat op(static_cast<int>(s.board.points.size()), 3, CV_64F);
  for (int i = 0; i < op.rows; ++i) {
    op.at<double>(i, 0) = s.board.points[i].x;
    op.at<double>(i, 1) = s.board.points[i].y;
    op.at<double>(i, 2) = s.board.points[i].z;
  }
  fs << "object_points" << op << "noise_px" << s.noise_px << "outlier_fraction"
     << s.outlier_fraction << "min_tilt_deg" << s.min_tilt_deg << "max_tilt_deg" << s.max_tilt_deg
     << "margin_px" << s.margin_px;
  if (s.board_warp != cv::Vec2d(0, 0)) fs << "board_warp" << std::vector<double>{s.board_warp[0], s.board_warp[1]};
  if (s.lens == Lens::KannalaBrandt || s.lens == Lens::DecentredFisheye)
    fs << "kb_coefficients" << std::vector<double>{s.kb[0], s.kb[1], s.kb[2], s.kb[3]};
  if (s.lens == Lens::DecentredFisheye)
    fs << "decentring" << std::vector<double>{s.decentring[0], s.decentring[1]} << "thin_prism"
       << std::vector<double>{s.thin_prism[0], s.thin_prism[1], s.thin_prism[2], s.thin_prism[3]};
  if (s.lens == Lens::DoubleSphere) fs << "double_sphere" << std::vector<double>{s.ds_xi, s.ds_alpha};
  if (s.tangential != cv::Vec2d(0, 0)) fs << "tangential" << std::vector<double>{s.tangential[0], s.tangential[1]};
  if (s.max_incidence_deg > 0) fs << "max_incidence_deg" << s.max_incidence_deg;
  if (s.partial_fraction > 0) fs << "partial_fraction" << s.partial_fraction;
  write_views(fs, "train_views", sim.train);
  write_views(fs, "test_views", sim.test);
  return fs.releaseAndGetString();
}

void write_truth(const std::string& path, const Simulation& sim, const std::string& generator) {
  write_file_atomic(path, format_truth_yaml(sim, generator));
}

Truth read_truth(const std::string& path) {
  cv::FileStorage fs;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "truth: cannot open");
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path, 0, "truth: cannot open");
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "truth: not a readable YAML file");
  }
  try {
    const Reader r{path, fs.root()};
    Truth t;
    SimulationSpec& s = t.sim.spec;
    t.generator = r.text(r.root, "generator");
    const std::string seed = r.text(r.root, "seed");
    char* end = nullptr;
    const unsigned long long sv = std::strtoull(seed.c_str(), &end, 10);
    if (seed.empty() || *end || sv > 4294967295ull) throw InputError(path, 0, "truth: bad seed");
    s.seed = static_cast<std::uint32_t>(sv);
    const auto lens = lens_from_name(r.text(r.root, "lens"));
    if (!lens) throw InputError(path, 0, "truth: unknown lens");
    s.lens = *lens;
    s.image_width = r.integer(r.root, "image_width");
    s.image_height = r.integer(r.root, "image_height");
    s.fx = r.real(r.root, "fx");
    s.fy = r.real(r.root, "fy");
    s.principal_point = {r.real(r.root, "cx"), r.real(r.root, "cy")};
    s.skew = r.real(r.root, "skew");
    const cv::Mat c = r.mat(r.root, "distortion_center", 1, 2);
    s.distortion_centre = {c.at<double>(0), c.at<double>(1)};
    s.board.width = r.integer(r.root, "board_width");
    s.board.height = r.integer(r.root, "board_height");
    if (s.board.width < 1 || s.board.height < 1) throw InputError(path, 0, "truth: bad board size");
    s.board.spacing = r.real(r.root, "square_size");
    s.board.unit = r.text(r.root, "length_unit");
    const int n = s.board.width * s.board.height;
    const cv::Mat op = r.mat(r.root, "object_points", n, 3);
    for (int i = 0; i < n; ++i)
      s.board.points.emplace_back(op.at<double>(i, 0), op.at<double>(i, 1), op.at<double>(i, 2));
    s.noise_px = r.real(r.root, "noise_px");
    s.outlier_fraction = r.real(r.root, "outlier_fraction");
    s.min_tilt_deg = r.real(r.root, "min_tilt_deg");
    s.max_tilt_deg = r.real(r.root, "max_tilt_deg");
    s.margin_px = r.real(r.root, "margin_px");
    if (!r.root["board_warp"].empty()) {
      const auto w = r.list(r.root, "board_warp", 2);
      s.board_warp = {w[0], w[1]};
    }
    if (s.lens == Lens::KannalaBrandt || s.lens == Lens::DecentredFisheye) {
      const auto k = r.list(r.root, "kb_coefficients", 4);
      s.kb = {k[0], k[1], k[2], k[3]};
    }
    if (s.lens == Lens::DecentredFisheye) {
      const auto p = r.list(r.root, "decentring", 2);
      const auto q = r.list(r.root, "thin_prism", 4);
      s.decentring = {p[0], p[1]};
      s.thin_prism = {q[0], q[1], q[2], q[3]};
    }
    if (s.lens == Lens::DoubleSphere) {
      const auto d = r.list(r.root, "double_sphere", 2);
      s.ds_xi = d[0];
      s.ds_alpha = d[1];
    }
    if (!r.root["tangential"].empty()) {
      const auto p = r.list(r.root, "tangential", 2);
      s.tangential = {p[0], p[1]};
    }
    if (!r.root["max_incidence_deg"].empty()) s.max_incidence_deg = r.real(r.root, "max_incidence_deg");
    if (!r.root["partial_fraction"].empty()) s.partial_fraction = r.real(r.root, "partial_fraction");
    t.sim.train = r.views("train_views", n);
    t.sim.test = r.views("test_views", n);
    s.n_images = static_cast<int>(t.sim.train.size());
    s.n_test_images = static_cast<int>(t.sim.test.size());
    return t;
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "truth: malformed content");
  }
}

}  // namespace decal

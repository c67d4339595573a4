// fisheye_partial_eval: the "real fisheye law, partial boards" measurement (bench/fisheye_partial.sh).
//
//   fisheye_partial_eval --fit-real CORNERS.vnl --board WxH --spacing S --image-size WxH
//       cv::fisheye::calibrate (CALIB_RECOMPUTE_EXTRINSIC | CALIB_FIX_SKEW) on a real camera's
//       corners; prints its K and D as `decal simulate` flags (the true lens of the simulation).
//   fisheye_partial_eval --truth truth.yaml --corners corners.vnl [LABEL=MODEL.yaml ...]
//       fits cv::fisheye::calibrate on the same corners (present corners only; started from the
//       truth's K with D = 0, as bench/accuracy.sh gives mrcal the truth's focal), then prints per
//       model (decal's YAML, and that fisheye fit) the projection difference to the true lens
//       over the observed region: core/calibrate/projection_diff.h with the implied rotation fitted
//       on, and the statistics taken over, the grid cells (60 across) inside the convex hull of
//       every observed corner (mrcal's projection_diff with the observed region as its focus),
//       and |dfx| |dfy| |dcx| |dcy| against the truth.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io/corners_io.h"
#include "core/sim/truth_io.h"
#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"
#include "validate/projector.h"

using namespace decal;

namespace {

class TrueLensProjector : public Projector {
 public:
  TrueLensProjector(const TrueLens& lens, cv::Size size, std::string name)
      : lens_(lens), size_(size), name_(std::move(name)) {}
  std::optional<cv::Point2d> project(const cv::Vec3d& v) const override { return lens_.project(v); }
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const override { return lens_.unproject(q); }
  cv::Size imager_size() const override { return size_; }
  std::string lensmodel() const override { return name_; }
  cv::Vec4d fxycxy() const override { return {lens_.fx, lens_.fy, lens_.cx, lens_.cy}; }

 private:
  TrueLens lens_;
  cv::Size size_;
  std::string name_;
};

struct Fit {
  cv::Matx33d K;
  cv::Vec4d D;
  double rms;
};

// OpenCV's fisheye calibration, run to convergence (maximum likelihood for its own law). `start`:
// CALIB_USE_INTRINSIC_GUESS from that K with D = 0 (OpenCV's own start, f = max(W, H) / pi, puts
// the corners of a 1280x800 image past 90 deg and its InitExtrinsics then fails on partial views).
Fit fisheye_fit(const Observations& obs, const Board& board, cv::Size size,
                const std::optional<cv::Matx33d>& start = std::nullopt) {
  std::vector<std::vector<cv::Point3d>> objs;
  std::vector<std::vector<cv::Point2d>> imgs;
  for (const View& v : obs.views) {
    std::vector<cv::Point3d> o;
    std::vector<cv::Point2d> q;
    for (size_t i = 0; i < v.points.size(); ++i)
      if (v.present(static_cast<int>(i))) o.push_back(board.points[i]), q.push_back(v.points[i]);
    objs.push_back(o);
    imgs.push_back(q);
  }
  Fit f;
  f.K = start ? *start : cv::Matx33d::eye();
  std::vector<cv::Vec3d> r, t;
  const int guess = start ? cv::fisheye::CALIB_USE_INTRINSIC_GUESS : 0;
  f.rms = cv::fisheye::calibrate(objs, imgs, size, f.K, f.D, r, t,
                                 cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW | guess,
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  return f;
}

TrueLens kb_lens(const Fit& f) {
  TrueLens l;
  l.lens = Lens::KannalaBrandt;
  l.fx = f.K(0, 0), l.fy = f.K(1, 1), l.cx = f.K(0, 2), l.cy = f.K(1, 2);
  l.kb = f.D;
  return l;
}

Board grid_board(const std::string& wxh, double spacing) {
  Board b;
  if (std::sscanf(wxh.c_str(), "%dx%d", &b.width, &b.height) != 2) throw InputError("--board: WxH");
  b.spacing = spacing;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) b.points.emplace_back(x * spacing, y * spacing, 0);
  return b;
}

void row(const std::string& label, const Projector& truth, const Projector& model,
         const ObservedRegion& region, double rms) {
  DiffOptions opt;
  const ImagerGrid grid = sample_imager(opt.gridn_width, std::nullopt, truth.imager_size());
  opt.fit_cells = cells_inside(grid, region);
  const DiffGrid d = projection_diff(truth, model, opt);
  const DiffStats s = diff_stats(d, &*opt.fit_cells);
  const cv::Vec4d a = model.fxycxy(), b = truth.fxycxy();
  std::printf("| %-28s | %7.3f | %7.3f | %5d/%d | %6.3f | %6.3f | %6.3f | %6.3f | %s |\n", label.c_str(),
              s.rms, s.max, s.cells, s.cells + s.missing, std::abs(a[0] - b[0]), std::abs(a[1] - b[1]),
              std::abs(a[2] - b[2]), std::abs(a[3] - b[3]),
              std::isfinite(rms) ? cv::format("%.4f", rms).c_str() : "");
}

int run(int argc, char** argv) {
  std::map<std::string, std::string> a;
  std::vector<std::pair<std::string, std::string>> models;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) == 0 && i + 1 < argc) {
      a[arg.substr(2)] = argv[++i];
    } else if (arg.find('=') != std::string::npos) {
      models.emplace_back(arg.substr(0, arg.find('=')), arg.substr(arg.find('=') + 1));
    } else {
      throw InputError("fisheye_partial_eval: unexpected argument " + arg);
    }
  }
  if (a.count("fit-real")) {
    int w = 0, h = 0;
    std::sscanf(a["image-size"].c_str(), "%dx%d", &w, &h);
    const Board board = grid_board(a["board"], std::stod(a["spacing"]));
    const Observations obs = read_corners_vnl(a["fit-real"], board.width, board.height);
    const Fit f = fisheye_fit(obs, board, {w, h});
    std::fprintf(stderr, "fisheye fit of %s: RMS %.4f px\n", a["fit-real"].c_str(), f.rms);
    std::printf("--fx %.17g --fy %.17g --principal-point %.17g,%.17g --kb %.17g,%.17g,%.17g,%.17g\n",
                f.K(0, 0), f.K(1, 1), f.K(0, 2), f.K(1, 2), f.D[0], f.D[1], f.D[2], f.D[3]);
    return 0;
  }
  const Truth truth = read_truth(a.at("truth"));
  const SimulationSpec& s = truth.sim.spec;
  const cv::Size size(s.image_width, s.image_height);
  const Observations obs = read_corners_vnl(a.at("corners"), s.board.width, s.board.height);
  const ObservedRegion region = observed_region({obs});
  const TrueLensProjector truth_projector(s.true_lens(), size, "truth");
  int present = 0, total = 0, partial = 0;
  for (const View& v : obs.views) {
    present += v.count_present();
    total += static_cast<int>(v.points.size());
    partial += v.count_present() < static_cast<int>(v.points.size());
  }
  std::printf("%zu views (%d partly out of frame), %d of %d corners present; observed region %.0f px^2\n\n",
              obs.views.size(), partial, present, total, region.area_px2());
  std::printf("| model                        | diff RMS | diff max | cells | |dfx| | |dfy| | |dcx| | |dcy| | fit RMS |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [label, path] : models) {
    const validate::LoadedModel m = validate::load_model(path);
    row(label, truth_projector, *m.projector, region, m.reprojection_rms_px.value_or(NAN));
  }
  const Fit f = fisheye_fit(obs, s.board, size, s.K());
  row("cv::fisheye::calibrate", truth_projector, TrueLensProjector(kb_lens(f), size, "fisheye"), region, f.rms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "fisheye_partial_eval: " << e.what() << "\n";
    return 2;
  }
}

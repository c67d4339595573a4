#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/coverage.h"
#include "core/camera/registry.h"
#include "core/calibrate/uncertainty.h"
#include "core/io/calibration_yaml.h"
#include "core/io/corners_io.h"
#include "core/sim/simulate.h"

using namespace decal;

namespace {

// The mean rotation (camera frame) taking the reference poses to the estimated ones.
cv::Vec3d mean_rotation(const std::vector<Pose>& estimated, const std::vector<Pose>& reference) {
  cv::Vec3d sum(0, 0, 0);
  for (size_t i = 0; i < estimated.size(); ++i) {
    cv::Matx33d Re, Rr;
    cv::Rodrigues(estimated[i].rvec, Re);
    cv::Rodrigues(reference[i].rvec, Rr);
    cv::Vec3d w;
    cv::Rodrigues(Re * Rr.t(), w);
    sum += w;
  }
  return sum / static_cast<double>(estimated.size());
}

cv::Point3d rotated(const cv::Vec3d& w, const cv::Point3d& v) {
  cv::Matx33d R;
  cv::Rodrigues(w, R);
  const cv::Vec3d r = R * cv::Vec3d(v.x, v.y, v.z);
  return {r[0], r[1], r[2]};
}

}  // namespace

// The predicted 1-sigma against the spread of calibrations over noise draws of the same views:
// rays fixed in the camera frame (the intrinsics' covariance alone), and rays fixed to the boards
// (the implied rotation). Zhang's method with poly-r2-r4: a fixed parameter set in every draw.
TEST_CASE("projection uncertainty predicts the spread over noise draws", "[uncertainty]") {
  const Board board = make_uniform_board(7, 5, 30.0, "mm");
  SimulationSpec spec = default_spec(Lens::Stereographic, 500, 640, 480, board);
  spec.n_images = 8;
  spec.n_test_images = 0;
  spec.seed = 3;
  const Simulation sim = simulate(spec);  // noise-free
  const Observations clean = observations_of(sim.train, board);
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "poly-r2-r4";
  opt.reject_outliers = false;
  const cv::Size size(640, 480);
  const Calibration reference = calibrate(board, clean, size, opt);
  const std::vector<cv::Point2d> pixels = {{319.5, 239.5}, {120, 90}, {520, 90}, {120, 390}, {520, 390}, {320, 60}};
  std::vector<cv::Point3d> rays;
  for (const auto& p : pixels) {
    const auto x = reference.unproject(p);
    REQUIRE(x);
    rays.emplace_back(x->x, x->y, 1.0);
  }

  const double noise = 0.3;
  const int draws = 40;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, noise);
  const size_t np = pixels.size();
  std::vector<std::vector<cv::Point2d>> fixed(np), turned(np);
  std::vector<double> predicted_fixed(np, 0), predicted_turned(np, 0);
  double noise_estimate = 0;
  for (int d = 0; d < draws; ++d) {
    Observations obs = clean;
    for (auto& v : obs.views)
      for (auto& q : v.points) q += cv::Point2d(gauss(rng), gauss(rng));
    const Calibration cal = calibrate(board, obs, size, opt);
    const ProjectionCovariances pc = projection_covariances(cal, board, obs, parameters_refined(cal, opt), pixels);
    noise_estimate += pc.noise_px / draws;
    const cv::Vec3d rho = mean_rotation(cal.poses, reference.poses);
    for (size_t k = 0; k < np; ++k) {
      const auto a = cal.project(rays[k]), b = cal.project(rotated(rho, rays[k]));
      REQUIRE(a);
      REQUIRE(b);
      fixed[k].push_back(*a);
      turned[k].push_back(*b);
      predicted_fixed[k] += (pc.fixed_ray[k](0, 0) + pc.fixed_ray[k](1, 1)) / draws;
      predicted_turned[k] += (pc.implied_rotation[k](0, 0) + pc.implied_rotation[k](1, 1)) / draws;
    }
  }
  CHECK(noise_estimate == Approx(noise).epsilon(0.05));
  // RMS distance from the mean over the draws against sqrt(trace) of the predicted covariance.
  const auto spread = [&](const std::vector<cv::Point2d>& q) {
    cv::Point2d mean(0, 0);
    for (const auto& p : q) mean += p / static_cast<double>(q.size());
    double s = 0;
    for (const auto& p : q) s += (p - mean).dot(p - mean);
    return std::sqrt(s / (q.size() - 1));
  };
  for (size_t k = 0; k < np; ++k) {
    const double sf = spread(fixed[k]), pf = std::sqrt(predicted_fixed[k]);
    const double st = spread(turned[k]), pt = std::sqrt(predicted_turned[k]);
    std::printf("pixel (%g, %g): fixed ray spread %.4f predicted %.4f; with the implied rotation %.4f predicted %.4f px\n",
                pixels[k].x, pixels[k].y, sf, pf, st, pt);
    CHECK(sf == Approx(pf).epsilon(0.2));
    CHECK(st == Approx(pt).epsilon(0.2));
  }
}

TEST_CASE("fewer views of the OpenCV sample give a larger projection uncertainty", "[uncertainty]") {
  const Board board = make_uniform_board(9, 6, 25.0, "mm");
  CornersReadOptions ro;
  ro.warn_skipped = false;
  const Observations all = read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left/corners.vnl", 9, 6, ro);
  REQUIRE(all.views.size() == 13);
  Observations six = all;
  six.views.resize(6);
  const CalibrateOptions opt;
  const Calibration c13 = calibrate(board, all, cv::Size(640, 480), opt);
  const Calibration c6 = calibrate(board, six, cv::Size(640, 480), opt);
  REQUIRE(c13.projection_uncertainty_px);
  REQUIRE(c6.projection_uncertainty_px);
  const cv::Vec3d u13 = *c13.projection_uncertainty_px, u6 = *c6.projection_uncertainty_px;
  std::printf("13 views: %.4f %.4f %.4f px; 6 views: %.4f %.4f %.4f px\n", u13[0], u13[1], u13[2], u6[0], u6[1], u6[2]);
  CHECK(u6[1] > 1.2 * u13[1]);
  CHECK(u13[0] <= u13[2]);
  CHECK(u13[1] <= u13[2]);
  // The noise is what the residuals say: close to the RMS per axis.
  REQUIRE(c13.uncertainty_map);
  CHECK(c13.uncertainty_map->noise_px == Approx(c13.rms / std::sqrt(2.0)).epsilon(0.1));
  // The YAML keys read back exactly.
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/decal_uncertainty_test.yaml";
  write_calibration_yaml(path, c13);
  const Calibration back = read_calibration_yaml(path);
  std::remove(path.c_str());
  REQUIRE(back.projection_uncertainty_px);
  CHECK(*back.projection_uncertainty_px == u13);
  REQUIRE(back.imager_coverage);
  CHECK(*back.imager_coverage == *c13.imager_coverage);
  REQUIRE(back.incidence_range_deg);
  CHECK(*back.incidence_range_deg == *c13.incidence_range_deg);
  // The valid region: closed, inside the image.
  const auto& region = c13.uncertainty_map->valid_region;
  REQUIRE(region.size() >= 4);
  CHECK(region.front() == region.back());
  for (const auto& p : region) {
    CHECK(p.x >= 0);
    CHECK(p.x <= 639);
    CHECK(p.y >= 0);
    CHECK(p.y <= 479);
  }
}

// Past a fisheye's image circle the lens has no projection: the map holds NaN there (not 0, which
// would count as certain), the valid region and the figures leave those grid points out. A
// double-sphere lens (xi 0.3, alpha 0.6) unprojects only |K^-1 q|^2 < 1 / (2 alpha - 1) = 5:
// with f = 160 px on 640 x 640 the circle of radius 358 px leaves the image's corners dark.
TEST_CASE("grid points without a projection are NaN and outside the valid region", "[uncertainty]") {
  const Board board = make_uniform_board(7, 5, 30.0, "mm");
  const double f = 160, xi = 0.3, alpha = 0.6;
  // The true camera and poses as the calibration (the solution up to the noise): the figures of
  // fill_projection_uncertainty and fill_coverage with a domain known exactly.
  Calibration cal;
  cal.camera.K = cv::Matx33d(f, 0, 319.5, 0, f, 319.5, 0, 0, 1);
  cal.camera.image_width = cal.camera.image_height = 640;
  cal.camera.distortion = std::shared_ptr<DistortionModel>(make_distortion_model("double-sphere", {xi, alpha}));
  // 30 views of the board (mm) 150-400 mm ahead, tilted up to ~35 deg, spread off the axis
  Observations obs;
  obs.width = board.width;
  obs.height = board.height;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> tilt(-0.6, 0.6), shift(-250, 250), depth(150, 400);
  std::normal_distribution<double> noise(0.0, 0.2);
  while (obs.views.size() < 30) {
    const Pose pose{{tilt(rng), tilt(rng), tilt(rng)}, {shift(rng) - 90, shift(rng) - 60, depth(rng)}};
    cv::Matx33d R;
    cv::Rodrigues(pose.rvec, R);
    View v;
    v.name = "view" + std::to_string(obs.views.size());
    for (int j = 0; j < board.size(); ++j) {
      const cv::Vec3d X = R * cv::Vec3d(board.points[j].x, board.points[j].y, board.points[j].z) + pose.tvec;
      const auto q = cal.project(cv::Point3d(X[0], X[1], X[2]));
      if (!q || q->x < 0 || q->y < 0 || q->x > 639 || q->y > 639) break;
      v.points.push_back(*q + cv::Point2d(noise(rng), noise(rng)));
    }
    if (static_cast<int>(v.points.size()) < board.size()) continue;
    v.weights.assign(board.size(), 1.0);
    obs.views.push_back(v);
    cal.poses.push_back(pose);
  }
  const double bound = 1.0 / (2 * alpha - 1);  // r^2 of the image circle, normalised
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "double-sphere";
  fill_projection_uncertainty(cal, board, obs, opt);
  fill_coverage(cal, board, obs);
  for (const auto& w : cal.warnings) INFO(w);
  REQUIRE(cal.uncertainty_map);
  const Calibration::UncertaintyMap& m = *cal.uncertainty_map;
  std::printf("double-sphere: noise %.4f px, uncertainty %.4f %.4f %.4f px, region %zu points\n", m.noise_px,
              (*cal.projection_uncertainty_px)[0], (*cal.projection_uncertainty_px)[1],
              (*cal.projection_uncertainty_px)[2], m.valid_region.size());
  int dark = 0, lit = 0;
  std::vector<cv::Point2f> region;
  for (const cv::Point2d& p : m.valid_region) region.emplace_back(float(p.x), float(p.y));
  REQUIRE(region.size() >= 4);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const cv::Point2d q(i * 639.0 / (m.nx - 1), j * 639.0 / (m.ny - 1));
      const cv::Point2d x((q.x - 319.5) / f, (q.y - 319.5) / f);
      const double r2 = x.dot(x), s = m.sigma_px[j * m.nx + i];
      INFO("grid point " << i << ", " << j << " r^2 " << r2 << " sigma " << s);
      if (r2 > 1.1 * bound) {
        ++dark;
        CHECK(std::isnan(s));
        CHECK(cv::pointPolygonTest(region, cv::Point2f(float(q.x), float(q.y)), true) < 30);
      } else if (r2 < 0.9 * bound) {
        ++lit;
        CHECK(std::isfinite(s));
      }
    }
  CHECK(dark > 30);
  CHECK(lit > 500);
  CHECK(std::isnan(worst_direction_sigma(cv::Matx22d(NAN, NAN, NAN, NAN))));
  // the median and max are over lit points only
  REQUIRE(cal.projection_uncertainty_px);
  CHECK(std::isfinite((*cal.projection_uncertainty_px)[2]));
  // coverage: among the 10 x 10 cells with a projection (the four corner cells have none)
  REQUIRE(cal.imager_coverage);
  CHECK(*cal.imager_coverage > 0);
  CHECK(*cal.imager_coverage <= 1);
}

namespace {

Observations bumblebee2_right(CornersReadOptions ro = {}) {
  ro.warn_skipped = false;
  return read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/tests/data/bumblebee2-right.vnl", 4, 6, ro);
}

}  // namespace

// A narrow camera, few views, OpenCV's 8 coefficients with the board's bow (what --model auto
// chooses on BoofCV's Bumblebee2 right camera): the fit's coefficients are large (k1 ~ -7) and
// its domain ends just past the image; the uncertainty is still there, from analytic Jacobians.
TEST_CASE("projection uncertainty exists for a narrow camera fitted by opencv8 with the bow", "[uncertainty]") {
  const Board board = make_uniform_board(4, 6, 30.0, "mm");
  const Observations obs = bumblebee2_right();
  REQUIRE(obs.views.size() == 11);
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "opencv8";
  opt.board_warp = true;
  const Calibration cal = calibrate(board, obs, cv::Size(640, 480), opt);
  for (const auto& w : cal.warnings) INFO(w);
  REQUIRE(cal.projection_uncertainty_px);
  const cv::Vec3d u = *cal.projection_uncertainty_px;
  std::printf("Bumblebee2 right, opencv8 + bow: uncertainty %.4f %.4f %.4f px, noise %.4f px\n", u[0], u[1], u[2],
              cal.uncertainty_map->noise_px);
  // mrcal's LENSMODEL_OPENCV8 fit of the same corners (no bow): 0.258 px at the centre, median
  // 0.39 px over its 30 x 23 grid (projection_uncertainty, atinfinity, worst direction)
  CHECK(u[0] > 0.1);
  CHECK(u[0] < 0.6);
  CHECK(u[1] < 1.0);
  CHECK(u[0] <= u[2]);
}

// The 1-sigma of fx fy cx cy against OpenCV's calibrateCamera stdDeviationsIntrinsics on the same
// views and model (8 coefficients, no bow, no outlier rejection). OpenCV 4.6 divides the squared
// residuals by N - P with N the corners, not their 2N coordinates: its figures are the covariance's
// times sqrt((2N - P) / (N - P)) (1.465 here; (J^T J)^-1 at its own solution, computed aside, gives
// exactly that). fx and fy agree to 3 %; cx and cy come out ~3x smaller than OpenCV's (decal's
// solution has a skew of 0.29 px and another centre): finite, and within a factor 4.
TEST_CASE("parameter sigmas agree with OpenCV's on the same views", "[uncertainty]") {
  CornersReadOptions ro;
  ro.warn_skipped = false;
  const Observations obs = read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left/corners.vnl", 9, 6, ro);
  const Board board = make_uniform_board(9, 6, 25.0, "mm");
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "opencv8";
  opt.reject_outliers = false;
  const Calibration cal = calibrate(board, obs, cv::Size(640, 480), opt);
  REQUIRE(cal.sigma_fxfycxcy);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const View& v : obs.views) {
    object.emplace_back();
    image.emplace_back();
    for (int j = 0; j < board.size(); ++j) {
      object.back().emplace_back(cv::Point3f(board.points[j]));
      image.back().emplace_back(cv::Point2f(v.points[j]));
    }
  }
  cv::Mat K, D, sd_in, sd_ex, per_view;
  std::vector<cv::Mat> rv, tv;
  const double rms = cv::calibrateCamera(object, image, cv::Size(640, 480), K, D, rv, tv, sd_in, sd_ex, per_view,
                                         cv::CALIB_RATIONAL_MODEL | cv::CALIB_USE_LU);
  const double n = double(obs.views.size()) * board.size(), p = 12 + 6.0 * obs.views.size();
  const double opencv_inflation = std::sqrt((2 * n - p) / (n - p));
  const cv::Vec4d d = *cal.sigma_fxfycxcy;
  cv::Vec4d o;
  for (int k = 0; k < 4; ++k) o[k] = sd_in.at<double>(k) / opencv_inflation;
  std::printf("opencv-left: decal sigma fx fy cx cy %.4f %.4f %.4f %.4f (RMS %.4f); OpenCV's / %.3f: %.4f %.4f %.4f %.4f "
              "(RMS %.4f)\n", d[0], d[1], d[2], d[3], cal.rms, opencv_inflation, o[0], o[1], o[2], o[3], rms);
  CHECK(cal.camera.K(0, 0) == Approx(K.at<double>(0, 0)).epsilon(0.01));
  CHECK(d[0] == Approx(o[0]).epsilon(0.1));
  CHECK(d[1] == Approx(o[1]).epsilon(0.1));
  for (int k = 2; k < 4; ++k) {
    CHECK(std::isfinite(d[k]));
    CHECK(d[k] > o[k] / 4);
    CHECK(d[k] < o[k] * 4);
  }
}

// The even half of the Bumblebee2 right camera (6 views) under opencv8: the views determine its
// centre (OpenCV: cx +- 1.5 px, cy +- 1.9 px), so decal calibrates it and calls nothing free.
TEST_CASE("a weakly determined rational fit is not called undetermined", "[uncertainty]") {
  Observations even = bumblebee2_right();
  for (size_t v = 0; v < even.views.size(); v += 2) even.views[v / 2] = even.views[v];
  even.views.resize(6);
  CalibrateOptions opt;
  opt.method = "zhang";
  opt.model = "opencv8";
  opt.board_warp = true;
  Calibration cal;
  REQUIRE_NOTHROW(cal = calibrate(make_uniform_board(4, 6, 30.0, "mm"), even, cv::Size(640, 480), opt));
  REQUIRE(cal.sigma_fxfycxcy);
  const cv::Vec4d d = *cal.sigma_fxfycxcy;
  std::printf("Bumblebee2 right, even half: sigma fx fy cx cy %.4f %.4f %.4f %.4f px\n", d[0], d[1], d[2], d[3]);
  for (int k = 0; k < 4; ++k) {
    CHECK(std::isfinite(d[k]));
    CHECK(d[k] < 5);
  }
}

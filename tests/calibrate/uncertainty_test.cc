#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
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

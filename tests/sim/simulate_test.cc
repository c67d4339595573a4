// The ground-truth simulator: lens mappings (Ricolfe-Viala 2013 eq. 22-26), the lens camera
// about a distortion centre, seeded poses, noise, outliers, and truth.yaml.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include <opencv2/calib3d.hpp>

#include "core/io/corners_io.h"
#include "core/error.h"
#include "core/sim/lens_camera.h"
#include "core/sim/lens_mapping.h"
#include "core/sim/portable_random.h"
#include "core/sim/simulate.h"
#include "core/sim/truth_io.h"

using namespace decal;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kAngleTol = 1e-12;  // rad: theta -> r -> theta is a few ulp of atan/asin
constexpr double kPixelTol = 1e-9;   // px: distort/undistort composes ~10 flops on ~1e3 px

SimulationSpec paper_spec() {  // Ricolfe-Viala 2013 §IV-A
  SimulationSpec s = default_spec(Lens::Stereographic, 750, 640, 480,
                                  make_uniform_board(11, 15, 19.8, "mm"));
  s.principal_point = {318, 243};
  s.skew = 1.09;
  s.distortion_centre = {315, 267};
  return s;
}

cv::Point3d to_camera(const Pose& pose, const cv::Point3d& P) {
  cv::Matx33d R;
  cv::Rodrigues(pose.rvec, R);
  const cv::Vec3d X = R * cv::Vec3d(P.x, P.y, P.z) + pose.tvec;
  return {X[0], X[1], X[2]};
}
}  // namespace

TEST_CASE("lens mappings match eq 22-26 and invert to 1e-12", "[sim]") {
  const double f = 750;
  const double t = 30 * kPi / 180;
  CHECK(*lens_radius(Lens::Rectilinear, f, t) == Approx(f * std::tan(t)).epsilon(1e-15));
  CHECK(*lens_radius(Lens::Stereographic, f, t) == Approx(401.923788646684).epsilon(1e-12));
  CHECK(*lens_radius(Lens::Equidistant, f, t) == Approx(f * kPi / 6).epsilon(1e-15));
  CHECK(*lens_radius(Lens::Equisolid, f, t) == Approx(388.228567653781).epsilon(1e-12));
  CHECK(*lens_radius(Lens::Orthographic, f, t) == Approx(375.0).epsilon(1e-15));
  CHECK(*lens_radius(Lens::Equisolid, f, kPi) == Approx(2 * f));
  CHECK(*lens_radius(Lens::Orthographic, f, kPi / 2) == Approx(f));
  for (Lens lens : all_lenses()) {
    INFO(lens_name(lens));
    CHECK(lens_from_name(lens_name(lens)) == lens);
    CHECK(*lens_radius(lens, f, 0) == 0);
    // theta -> r -> theta over the whole domain (open ends stay 1e-6 inside). Within 0.05 rad
    // of the end of the domain orthographic and equisolid have dr/dtheta -> 0, so r's rounding
    // (eps r) moves theta by eps r / (dr/dtheta): the bound is conditioned there.
    const double top = lens_max_angle(lens) - 1e-6;
    for (int k = 0; k <= 200; ++k) {
      const double theta = top * k / 200;
      const auto r = lens_radius(lens, f, theta);
      REQUIRE(r);
      const auto back = lens_angle(lens, f, *r);
      REQUIRE(back);
      double tol = kAngleTol;
      if (theta > lens_max_angle(lens) - 0.05) {
        const double h = 1e-7;
        const double slope = (*r - *lens_radius(lens, f, theta - h)) / h;
        tol += 4e-16 * *r / slope;
      }
      CHECK(std::abs(*back - theta) <= tol);
    }
    // first-order agreement of all five at theta -> 0: r = f theta (1 + O(theta^2))
    CHECK(*lens_radius(lens, f, 1e-4) / (f * 1e-4) == Approx(1).epsilon(1e-8));
    // strictly increasing
    CHECK(*lens_radius(lens, f, 0.5) < *lens_radius(lens, f, 0.6));
    // outside the domain
    CHECK_FALSE(lens_radius(lens, f, -1e-9));
    CHECK_FALSE(lens_radius(lens, f, kPi + 1e-9));
    CHECK_FALSE(lens_radius(lens, f, std::nan("")));
    CHECK_FALSE(lens_radius(lens, 0.0, 0.1));
    CHECK_FALSE(lens_angle(lens, f, -1e-9));
    CHECK_FALSE(lens_angle(lens, -f, 1));
  }
  CHECK_FALSE(lens_radius(Lens::Rectilinear, f, kPi / 2));
  CHECK_FALSE(lens_radius(Lens::Orthographic, f, kPi / 2 + 1e-9));
  CHECK_FALSE(lens_radius(Lens::Stereographic, f, kPi));
  CHECK_FALSE(lens_angle(Lens::Orthographic, f, f * 1.000001));
  CHECK_FALSE(lens_angle(Lens::Equisolid, f, 2 * f * 1.000001));
  CHECK_FALSE(lens_angle(Lens::Equidistant, f, f * kPi * 1.000001));
  CHECK(lens_angle(Lens::Stereographic, f, 1e9));  // unbounded r range
  CHECK_FALSE(lens_from_name("fisheye"));
}

TEST_CASE("lens camera is radial about its centre and inverts on the image", "[sim]") {
  for (Lens lens : all_lenses()) {
    INFO(lens_name(lens));
    LensCamera cam;
    cam.lens = lens;
    cam.K = cv::Matx33d(700, 1.09, 318, 0, 690, 243, 0, 0, 1);
    cam.centre = {315, 267};
    const cv::Matx22d A(700, 1.09, 0, 690);
    for (int i = 0; i <= 16; ++i)
      for (int j = 0; j <= 12; ++j) {
        const cv::Point2d q_u(-100 + 840.0 * i / 16, -100 + 680.0 * j / 12);  // beyond the edges
        const auto q_d = cam.distort(q_u);
        REQUIRE(q_d);
        const auto back = cam.undistort(*q_d);
        REQUIRE(back);
        CHECK(cv::norm(*back - q_u) <= kPixelTol);
        // radial in the coordinates normalised by A: m_d parallel to m_u, |m_d| = R(atan|m_u|)
        const cv::Vec2d m_u = A.inv() * cv::Vec2d(q_u.x - cam.centre.x, q_u.y - cam.centre.y);
        const cv::Vec2d m_d = A.inv() * cv::Vec2d(q_d->x - cam.centre.x, q_d->y - cam.centre.y);
        CHECK(std::abs(m_u[0] * m_d[1] - m_u[1] * m_d[0]) <= 1e-12);
        CHECK(m_u.dot(m_d) >= 0);
        CHECK(cv::norm(m_d) ==
              Approx(*lens_radius(lens, 1.0, std::atan(cv::norm(m_u)))).epsilon(1e-12).margin(1e-15));
      }
    // the centre is a fixed point
    CHECK(*cam.distort(cam.centre) == cam.centre);
  }
  // orthographic images nothing beyond |m_d| = 1
  LensCamera ortho;
  ortho.lens = Lens::Orthographic;
  ortho.K = cv::Matx33d(100, 0, 320, 0, 100, 240, 0, 0, 1);
  ortho.centre = {320, 240};
  CHECK_FALSE(ortho.undistort({320 + 100.001, 240}));
  CHECK(ortho.undistort({320 + 99.9, 240}));
}

TEST_CASE("lens camera with centre at the principal point follows r = f R(theta)", "[sim]") {
  PortableRandom rng(7, 0);
  for (Lens lens : all_lenses()) {
    INFO(lens_name(lens));
    LensCamera cam;
    cam.lens = lens;
    const double f = 400;
    cam.K = cv::Matx33d(f, 0, 319.5, 0, f, 239.5, 0, 0, 1);
    cam.centre = {319.5, 239.5};
    for (int k = 0; k < 200; ++k) {
      const cv::Point3d X(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.2, 3));
      const double theta = std::acos(X.z / cv::norm(X));  // true incidence angle
      const auto q = cam.project(X);
      REQUIRE(q);
      const cv::Point2d d = *q - cam.centre;
      CHECK(cv::norm(d) == Approx(*lens_radius(lens, f, theta)).epsilon(1e-12));
      CHECK(std::atan2(d.y, d.x) == Approx(std::atan2(X.y, X.x)).margin(1e-12));  // azimuth kept
    }
    CHECK_FALSE(cam.project({1, 1, 0}));
    CHECK_FALSE(cam.project({1, 1, -1}));
  }
  // rectilinear is exactly the pin-hole, whatever the centre
  LensCamera rect;
  rect.K = cv::Matx33d(750, 1.09, 318, 0, 745, 243, 0, 0, 1);
  rect.centre = {315, 267};
  const cv::Point3d X(0.3, -0.2, 1.7);
  CHECK(*rect.project(X) == *rect.ideal_pixel(X));
}

TEST_CASE("portable random numbers have the right moments and mt19937 is the standard one", "[sim]") {
  std::mt19937 standard;  // C++ standard [rand.predef]: the 10000th output of the default seed
  standard.discard(9999);
  CHECK(standard() == 4123659995u);
  PortableRandom rng(1, 1);
  double su = 0, sn = 0, sn2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform01();
    REQUIRE(u >= 0);
    REQUIRE(u < 1);
    su += u;
    const double z = rng.normal();
    sn += z, sn2 += z * z;
  }
  CHECK(su / n == Approx(0.5).margin(0.005));  // sd of the mean 0.0009
  CHECK(sn / n == Approx(0).margin(0.015));    // sd 0.003
  CHECK(sn2 / n == Approx(1).margin(0.02));    // sd 0.0045
  int hist[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i) ++hist[rng.index(3)];
  for (int h : hist) CHECK(std::abs(h - 1000) < 120);
  PortableRandom a(5, 2), b(5, 2), c(5, 3);
  const double va = a.uniform01();
  CHECK(va == b.uniform01());
  CHECK(va != c.uniform01());
}

TEST_CASE("noise-free simulation reproduces its truth and keeps poses realistic", "[sim]") {
  const SimulationSpec spec = paper_spec();
  const Simulation sim = simulate(spec);
  REQUIRE(sim.train.size() == 15);
  REQUIRE(sim.test.size() == 5);
  const LensCamera cam = spec.camera();
  const double W = spec.image_width, H = spec.image_height;
  // image corners (0,0), (W-1,0), (0,H-1), (W-1,H-1): the nearest simulated corner of any view
  double nearest[4] = {1e9, 1e9, 1e9, 1e9};
  for (const auto* views : {&sim.train, &sim.test})
    for (const SimulatedView& v : *views) {
      INFO(v.name);
      CHECK(v.tilt_deg >= 10);
      CHECK(v.tilt_deg <= 60);
      cv::Matx33d R;
      cv::Rodrigues(v.cam_from_board.rvec, R);
      CHECK(std::acos(R(2, 2)) * 180 / kPi == Approx(v.tilt_deg).margin(1e-9));
      for (size_t i = 0; i < spec.board.points.size(); ++i) {
        const cv::Point3d X = to_camera(v.cam_from_board, spec.board.points[i]);
        REQUIRE(X.z > 0);
        CHECK(cv::norm(*cam.ideal_pixel(X) - v.ideal[i]) <= kPixelTol);
        CHECK(cv::norm(*cam.distort(v.ideal[i]) - v.distorted[i]) == 0);
        CHECK(v.observed[i] == v.distorted[i]);  // noise 0
        const cv::Point2d& q = v.distorted[i];
        CHECK(q.x >= spec.margin_px);
        CHECK(q.y >= spec.margin_px);
        CHECK(q.x <= W - 1 - spec.margin_px);
        CHECK(q.y <= H - 1 - spec.margin_px);
        const cv::Point2d corners[4] = {{0, 0}, {W - 1, 0}, {0, H - 1}, {W - 1, H - 1}};
        for (int k = 0; k < 4; ++k) nearest[k] = std::min(nearest[k], cv::norm(q - corners[k]));
        CHECK(v.outlier[i] == 0);
      }
    }
  // the image corners are covered: some corner within 10% of the diagonal (80 px) of each
  for (double d : nearest) CHECK(d < 80);
  // the truth's K and centre are the spec's
  CHECK(spec.K()(0, 1) == 1.09);
  CHECK(cam.centre == cv::Point2d(315, 267));
}

TEST_CASE("same seed gives identical files and a different seed differs", "[sim]") {
  SimulationSpec spec = paper_spec();
  spec.noise_px = 1;
  spec.outlier_fraction = 0.01;
  const Simulation a = simulate(spec), b = simulate(spec);
  const Observations oa = observations_of(a.train, spec.board);
  CHECK(format_truth_yaml(a, "g") == format_truth_yaml(b, "g"));
  CHECK(format_corners_vnl(oa, "g") == format_corners_vnl(observations_of(b.train, spec.board), "g"));
  spec.seed = 2;
  const Simulation c = simulate(spec);
  CHECK(format_truth_yaml(a, "g") != format_truth_yaml(c, "g"));
  CHECK(format_corners_vnl(oa, "g") != format_corners_vnl(observations_of(c.train, spec.board), "g"));
  // noise and outliers come from their own streams: the poses do not depend on them
  spec.seed = 1;
  spec.noise_px = 0;
  spec.outlier_fraction = 0;
  const Simulation d = simulate(spec);
  for (size_t k = 0; k < a.train.size(); ++k) CHECK(d.train[k].distorted == a.train[k].distorted);
  // nor the test views on the number of training views
  spec.n_images = 4;
  const Simulation e = simulate(spec);
  for (size_t k = 0; k < a.test.size(); ++k) CHECK(e.test[k].distorted == a.test[k].distorted);
}

TEST_CASE("noise has the requested sigma and outliers the requested count", "[sim]") {
  SimulationSpec spec = paper_spec();
  spec.noise_px = 1.0;
  const Simulation noisy = simulate(spec);
  double s = 0, s2 = 0;
  int n = 0;
  for (const SimulatedView& v : noisy.train)
    for (size_t i = 0; i < v.observed.size(); ++i) {
      const cv::Point2d e = v.observed[i] - v.distorted[i];
      s += e.x + e.y, s2 += e.x * e.x + e.y * e.y, n += 2;
    }
  CHECK(s / n == Approx(0).margin(0.06));             // 4950 samples: sd of the mean 0.014
  CHECK(std::sqrt(s2 / n) == Approx(1.0).margin(0.04));  // sd of the estimate 0.01

  spec.noise_px = 0;
  for (double fraction : {0.0, 0.01, 0.05, 0.2}) {
    INFO(fraction);
    spec.outlier_fraction = fraction;
    const Simulation sim = simulate(spec);
    const size_t total = sim.train.size() * spec.board.points.size();
    size_t count = 0;
    for (const SimulatedView& v : sim.train)
      for (size_t i = 0; i < v.observed.size(); ++i) {
        const double moved = cv::norm(v.observed[i] - v.distorted[i]);
        const cv::Point2d& q = v.observed[i];
        CHECK((q.x >= 0 && q.y >= 0 && q.x <= 639 && q.y <= 479));
        if (v.outlier[i]) {
          ++count;
          CHECK(moved >= 5 - 1e-9);
          CHECK(moved <= 50 + 1e-9);
        } else {
          CHECK(moved == 0);
        }
      }
    CHECK(count == static_cast<size_t>(std::llround(fraction * total)));
    for (const SimulatedView& v : sim.test)
      for (unsigned char o : v.outlier) CHECK(o == 0);
  }
}

TEST_CASE("truth.yaml reads back bit-exactly", "[sim]") {
  SimulationSpec spec = paper_spec();
  spec.noise_px = 0.5;
  spec.outlier_fraction = 0.02;
  spec.seed = 4000000000u;
  spec.n_images = 4;
  spec.n_test_images = 2;
  const Simulation sim = simulate(spec);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("decal-sim-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "truth.yaml").string();
  write_truth(path, sim, "decal simulate --test (seed 4000000000)");
  const Truth t = read_truth(path);
  CHECK(t.generator == "decal simulate --test (seed 4000000000)");
  const SimulationSpec& r = t.sim.spec;
  CHECK(r.seed == 4000000000u);
  CHECK(r.lens == Lens::Stereographic);
  CHECK(r.K() == spec.K());
  CHECK(r.distortion_centre == spec.distortion_centre);
  CHECK(r.image_width == 640);
  CHECK(r.image_height == 480);
  CHECK(r.board.width == 11);
  CHECK(r.board.points == spec.board.points);
  CHECK(r.board.unit == "mm");
  CHECK(r.noise_px == 0.5);
  CHECK(r.outlier_fraction == 0.02);
  REQUIRE(t.sim.train.size() == 4);
  REQUIRE(t.sim.test.size() == 2);
  for (size_t k = 0; k < 4; ++k) {
    CHECK(t.sim.train[k].name == sim.train[k].name);
    CHECK(t.sim.train[k].cam_from_board.rvec == sim.train[k].cam_from_board.rvec);
    CHECK(t.sim.train[k].cam_from_board.tvec == sim.train[k].cam_from_board.tvec);
    CHECK(t.sim.train[k].ideal == sim.train[k].ideal);
    CHECK(t.sim.train[k].distorted == sim.train[k].distorted);
    CHECK(t.sim.train[k].outlier == sim.train[k].outlier);
  }
  CHECK(t.sim.test[1].distorted == sim.test[1].distorted);
  // a truth file that lacks a key is an input error naming the file
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "lens" << "stereographic";
  }
  CHECK_THROWS_WITH(read_truth(path), Catch::Contains(path) && Catch::Contains("missing key"));
  CHECK_THROWS_AS(read_truth((dir / "absent.yaml").string()), InputError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("bad simulation specs are input errors and an impossible lens a numerical one", "[sim]") {
  const SimulationSpec good = paper_spec();
  auto bad = [&](auto change) {
    SimulationSpec s = good;
    change(s);
    return s;
  };
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.fx = 0; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.fy = -1; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.principal_point = {700, 10}; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.distortion_centre = {10, -1}; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.noise_px = -0.1; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.outlier_fraction = 1.5; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.n_images = 0; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.n_test_images = -1; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.max_tilt_deg = 95; })), InputError);
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) { s.skew = 800; })), InputError);
  // orthographic with f = 150 px images a circle of radius 150 px: the image corners are dark
  CHECK_THROWS_AS(simulate(bad([](SimulationSpec& s) {
                    s.lens = Lens::Orthographic;
                    s.fx = s.fy = 150;
                  })),
                  NumericalError);
}

TEST_CASE("every lens simulates the accuracy table's set-ups with the corners inside the image", "[sim]") {
  struct Case { Lens lens; double f; };
  for (const Case c : {Case{Lens::Stereographic, 250}, Case{Lens::Equisolid, 320},
                       Case{Lens::Equidistant, 300}, Case{Lens::Orthographic, 450},
                       Case{Lens::Rectilinear, 400}}) {
    INFO(lens_name(c.lens) << " f " << c.f);
    SimulationSpec s = default_spec(c.lens, c.f, 640, 480, make_uniform_board(11, 15, 19.8, "mm"));
    s.distortion_centre = {340, 255};  // 25 px from the principal point
    s.noise_px = 0.1;
    const Simulation sim = simulate(s);
    double max_theta = 0;
    for (const SimulatedView& v : sim.train)
      for (size_t i = 0; i < v.distorted.size(); ++i) {
        CHECK(v.observed[i].x >= 0);
        CHECK(v.observed[i].x <= 639);
        CHECK(v.observed[i].y >= 0);
        CHECK(v.observed[i].y <= 479);
        const cv::Point3d X = to_camera(v.cam_from_board, s.board.points[i]);
        max_theta = std::max(max_theta, std::acos(X.z / cv::norm(X)));
      }
    if (c.lens == Lens::Stereographic) CHECK(max_theta * 180 / kPi > 55);  // a wide-angle set
  }
}

TEST_CASE("a tilt range of zero gives fronto-parallel boards when asked", "[sim]") {
  SimulationSpec s = paper_spec();
  s.min_tilt_deg = s.max_tilt_deg = 0;
  s.n_images = 9;
  s.n_test_images = 0;
  const Simulation sim = simulate(s);
  REQUIRE(sim.train.size() == 9);
  CHECK(sim.test.empty());
  for (const SimulatedView& v : sim.train) CHECK(v.tilt_deg < 1e-5);
}

TEST_CASE("stereographic about an offset centre is exactly a one-parameter division model", "[sim]") {
  // r_u = f tan(theta) = r_d / (1 - r_d^2 / (4 f^2)) for r_d = 2 f tan(theta/2): a Pixel-domain
  // division model about c with lambda = -1/(4 f^2) (fx = fy, no skew) represents the lens.
  SimulationSpec s = paper_spec();
  s.skew = 0;
  s.n_images = 3;
  s.n_test_images = 0;
  const Simulation sim = simulate(s);
  const cv::Point2d c = s.distortion_centre;
  for (const SimulatedView& v : sim.train)
    for (size_t i = 0; i < v.ideal.size(); ++i) {
      const cv::Point2d d = v.distorted[i] - c;
      const cv::Point2d u = d * (1.0 / (1.0 - d.dot(d) / (4 * s.fx * s.fx)));
      CHECK(cv::norm(c + u - v.ideal[i]) <= kPixelTol);
    }
}

TEST_CASE("absurd noise is a numerical failure and not an endless loop", "[sim]") {
  SimulationSpec s = paper_spec();
  s.noise_px = 1e7;
  CHECK_THROWS_AS(simulate(s), NumericalError);
}

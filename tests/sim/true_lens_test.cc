// The simulator's lens laws beyond the mappings (kannala-brandt, double-sphere, tangential
// decentring), the field stop, partly visible boards and their truth.yaml.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io/corners_io.h"
#include "core/sim/simulate.h"
#include "core/sim/true_lens.h"
#include "core/sim/truth_io.h"

using namespace decal;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
// cv::fisheye::calibrate of samples/fisheye-jy/corners.vnl (bench/fisheye_partial_eval --fit-real)
// (its law stops growing at 92 deg), and a wide law that grows to 180 deg
const cv::Vec4d kJy(-0.0014613251123724166, -0.0032986267685424018, 0.0060576539447134, -0.0037421285425784669);
const cv::Vec4d kWide(-0.03, 0.002, 0, 0);

TrueLens kb_lens(double f, const cv::Vec4d& k) {
  TrueLens l;
  l.lens = Lens::KannalaBrandt;
  l.fx = f, l.fy = f * 1.004, l.cx = 620.5, l.cy = 381.9;
  l.kb = k;
  return l;
}

TrueLens ds_lens(double xi, double alpha) {
  TrueLens l;
  l.lens = Lens::DoubleSphere;
  l.fx = 350, l.fy = 352, l.cx = 640, l.cy = 400;
  l.xi = xi, l.alpha = alpha;
  return l;
}

cv::Vec3d ray_at(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

double angle_between(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::atan2(cv::norm(a.cross(b)), a.dot(b));
}

double off_axis(const cv::Vec3d& v) { return std::atan2(std::hypot(v[0], v[1]), v[2]); }

// project -> unproject returns the ray, and unproject -> project the pixel, up to `limit`.
void check_round_trip(const TrueLens& lens, double limit) {
  int past_90 = 0;
  for (double theta = 0; theta <= limit; theta += limit / 40)
    for (double phi = -3; phi < 3.2; phi += 0.7) {
      INFO("theta " << theta / kDeg << " phi " << phi);
      const cv::Vec3d v = ray_at(theta, phi);
      const auto q = lens.project(v);
      REQUIRE(q);
      const auto back = lens.unproject(*q);
      REQUIRE(back);
      CHECK(angle_between(*back, v) < 1e-11);
      CHECK(cv::norm(*back) == Approx(1).epsilon(1e-14));
      CHECK(cv::norm(*lens.project(*back) - *q) < 1e-8);
      CHECK(cv::norm(*lens.project(v * 7.5) - *q) < 1e-9);  // any length
      past_90 += v[2] < 0;
    }
  if (limit > kPi / 2 + 0.1) CHECK(past_90 > 10);
}

cv::Vec3d to_camera(const Pose& pose, const cv::Point3d& P) {
  cv::Matx33d R;
  cv::Rodrigues(pose.rvec, R);
  return R * cv::Vec3d(P.x, P.y, P.z) + pose.tvec;
}

SimulationSpec kb_spec(double f, const cv::Vec4d& k = kJy) {
  SimulationSpec s = default_spec(Lens::KannalaBrandt, f, 1280, 800, make_uniform_board(10, 7, 30, "mm"));
  s.fy = f * 1.004;
  s.kb = k;
  s.n_images = 12;
  s.n_test_images = 2;
  return s;
}
}  // namespace

TEST_CASE("kannala-brandt: round trips to 110 deg, the law's domain, OpenCV's law", "[sim]") {
  const TrueLens jy = kb_lens(558, kJy), wide = kb_lens(380, kWide);
  CHECK(jy.reach() / kDeg == Approx(92).margin(2));
  check_round_trip(jy, jy.reach() - 1e-6);
  CHECK(wide.reach() == kPi);
  check_round_trip(wide, 175 * kDeg);
  // equidistant when k = 0: |q - c| = f theta, also behind the lens
  const TrueLens eq = kb_lens(300, {0, 0, 0, 0});
  CHECK(eq.reach() == kPi);
  const auto q = eq.project(ray_at(2.0, 0));
  CHECK(q->x - eq.cx == Approx(600).epsilon(1e-14));
  CHECK(q->y == eq.cy);
  check_round_trip(eq, 170 * kDeg);
  // a law that turns over: 1 + 3 k1 t^2 = 0 at t = 1 rad; beyond it nothing is imaged
  const TrueLens fold = kb_lens(300, {-1.0 / 3, 0, 0, 0});
  CHECK(fold.reach() == Approx(1.0).epsilon(1e-12));
  CHECK(fold.project(ray_at(1.02, 0.3)) == std::nullopt);
  CHECK(fold.unproject({fold.cx + 300 * 0.7, fold.cy}) == std::nullopt);  // theta_d(1) = 2/3
  check_round_trip(fold, 0.999);
  // the field stop
  TrueLens stopped = wide;
  stopped.max_incidence = 100 * kDeg;
  CHECK(stopped.project(ray_at(99 * kDeg, 1)));
  CHECK_FALSE(stopped.project(ray_at(101 * kDeg, 1)));
  CHECK_FALSE(stopped.unproject(*wide.project(ray_at(101 * kDeg, 1))));
  // the same numbers as cv::fisheye::projectPoints in front of the camera
  std::vector<cv::Point3d> X;
  for (double theta = 0.05; theta < 1.5; theta += 0.1) X.push_back(cv::Point3d(ray_at(theta, theta * 3)) * 2.0);
  std::vector<cv::Point2d> cvq;
  const cv::Matx33d K(jy.fx, 0, jy.cx, 0, jy.fy, jy.cy, 0, 0, 1);
  cv::fisheye::projectPoints(X, cvq, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, jy.kb);
  for (size_t i = 0; i < X.size(); ++i) CHECK(cv::norm(*jy.project(cv::Vec3d(X[i])) - cvq[i]) < 1e-9);
}

TEST_CASE("double-sphere: round trips past 90 deg, its valid domain, known special cases", "[sim]") {
  const TrueLens bf = ds_lens(-0.18, 0.59);  // of the order of Usenko et al. 2018's wide-lens fits
  // w1 = (1 - a)/a, w2 = (w1 + xi)/sqrt(2 w1 xi + xi^2 + 1): z > -w2 |X|
  const double w1 = (1 - 0.59) / 0.59, w2 = (w1 - 0.18) / std::sqrt(2 * w1 * -0.18 + 0.18 * 0.18 + 1);
  CHECK(bf.reach() == Approx(std::acos(-w2)).epsilon(1e-14));
  CHECK(bf.reach() > 120 * kDeg);
  check_round_trip(bf, bf.reach() - 1e-3);
  CHECK_FALSE(bf.project(ray_at(bf.reach() + 1e-3, 0.5)));
  const TrueLens wide = ds_lens(0.6, 0.3);
  CHECK(wide.reach() / kDeg == Approx(138.7).margin(0.1));
  check_round_trip(wide, wide.reach() - 1e-3);
  // alpha = 0.5, xi = 0: m = 2 (x, y) / (|X| + z), the stereographic law r = 2 f tan(theta / 2)
  const TrueLens st = ds_lens(0, 0.5);
  for (double theta : {0.3, 1.2, 2.0, 2.8}) {
    const auto q = st.project(ray_at(theta, 0));
    CHECK(q->x - st.cx == Approx(2 * st.fx * std::tan(theta / 2)).epsilon(1e-13));
  }
  // alpha = 0, xi = 0: a pin-hole camera
  const TrueLens pin = ds_lens(0, 0);
  CHECK(pin.project({0.3, -0.2, 1.0})->x == Approx(pin.cx + 0.3 * pin.fx).epsilon(1e-15));
  CHECK(pin.project({0.3, -0.2, 1.0})->y == Approx(pin.cy - 0.2 * pin.fy).epsilon(1e-15));
  CHECK_FALSE(pin.project({0.3, -0.2, -1.0}));
  // alpha > 0.5: the image is a disc of radius 1/sqrt(2 alpha - 1) (normalised)
  CHECK_FALSE(bf.unproject({bf.cx + bf.fx * 1.01 / std::sqrt(2 * 0.59 - 1), bf.cy}));
}

TEST_CASE("tangential decentring on top of any lens: OpenCV's p1, p2, inverted exactly", "[sim]") {
  TrueLens kb = kb_lens(380, kWide);
  kb.tangential = {1.5e-3, -8e-4};
  check_round_trip(kb, 110 * kDeg);
  // the decentring of the normalised distorted point, as OpenCV writes it
  const cv::Vec3d v = ray_at(0.8, 0.9);
  const TrueLens plain = kb_lens(380, kWide);
  const auto q0 = plain.project(v), q1 = kb.project(v);
  const double x = (q0->x - kb.cx) / kb.fx, y = (q0->y - kb.cy) / kb.fy, r2 = x * x + y * y;
  CHECK(q1->x == Approx(kb.cx + kb.fx * (x + 2 * 1.5e-3 * x * y - 8e-4 * (r2 + 2 * x * x))).epsilon(1e-14));
  CHECK(q1->y == Approx(kb.cy + kb.fy * (y + 1.5e-3 * (r2 + 2 * y * y) - 2 * 8e-4 * x * y)).epsilon(1e-14));
  TrueLens ds = ds_lens(-0.18, 0.59);
  ds.tangential = {-1e-3, 2e-3};
  check_round_trip(ds, 115 * kDeg);
  // a mapping lens: the same as the classic camera without decentring, decentred about its centre
  TrueLens st;
  st.lens = Lens::Stereographic;
  st.fx = st.fy = 750, st.cx = 318, st.cy = 243, st.skew = 1.09, st.centre = {315, 267};
  const LensCamera cam = st.mapping_camera();
  const cv::Vec3d X(0.2, -0.3, 1);
  CHECK(*st.project(X) == *cam.project({X[0], X[1], X[2]}));
  st.tangential = {1e-3, 1e-3};
  CHECK(cv::norm(*st.project(X) - *cam.project({X[0], X[1], X[2]})) > 0.1);
  check_round_trip(st, 60 * kDeg);
}

TEST_CASE("a kannala-brandt simulation is cv::fisheye::projectPoints of its poses", "[sim]") {
  SimulationSpec spec = kb_spec(558.48);
  spec.noise_px = 0.2;
  const Simulation sim = simulate(spec);
  const cv::Matx33d K = spec.K();
  for (const SimulatedView& v : sim.train) {
    REQUIRE(v.complete());  // no flag asks for missing corners
    std::vector<cv::Point2d> q;
    cv::fisheye::projectPoints(spec.board.points, q, v.cam_from_board.rvec, v.cam_from_board.tvec, K, spec.kb);
    for (size_t i = 0; i < q.size(); ++i) {
      CHECK(cv::norm(q[i] - v.distorted[i]) < 1e-9);
      CHECK(cv::norm(v.observed[i] - v.distorted[i]) < 2);
    }
  }
}

TEST_CASE("partial views: missing corners, every present one inside the image", "[sim]") {
  SimulationSpec spec = kb_spec(558.48);
  spec.partial_fraction = 0.5;
  spec.noise_px = 0.2;
  spec.outlier_fraction = 0.01;
  spec.n_images = 20;
  const Simulation sim = simulate(spec);
  const TrueLens lens = spec.true_lens();
  int partial = 0, outliers = 0;
  for (const SimulatedView& v : sim.train) {
    INFO(v.name);
    int present = 0;
    for (size_t i = 0; i < v.present.size(); ++i) {
      const cv::Vec3d X = to_camera(v.cam_from_board, spec.board.points[i]);
      const cv::Point2d q = *lens.project(X);
      CHECK(cv::norm(q - v.distorted[i]) < 1e-9);
      const bool inside = q.x >= spec.margin_px && q.y >= spec.margin_px &&
                          q.x <= spec.image_width - 1 - spec.margin_px && q.y <= spec.image_height - 1 - spec.margin_px;
      CHECK(bool(v.present[i]) == inside);
      present += v.present[i];
      outliers += v.outlier[i];
      if (v.outlier[i]) CHECK(v.present[i]);
    }
    partial += present < static_cast<int>(v.present.size());
    CHECK(present >= 0.3 * v.present.size());
  }
  CHECK(partial == 10);  // round(0.5 * 20)
  CHECK(outliers > 0);
  // written `- - -` and read back missing
  const Observations obs = observations_of(sim.train, spec.board);
  const std::string text = format_corners_vnl(obs);
  std::istringstream in(text);
  const Observations back = parse_corners_vnl(in, "sim", 10, 7);
  REQUIRE(back.views.size() == sim.train.size());
  for (size_t k = 0; k < back.views.size(); ++k)
    for (size_t i = 0; i < sim.train[k].present.size(); ++i) {
      CHECK(back.views[k].present(static_cast<int>(i)) == bool(sim.train[k].present[i]));
      if (sim.train[k].present[i]) CHECK(back.views[k].points[i] == sim.train[k].observed[i]);
    }
  CHECK(text.find(" - - -\n") != std::string::npos);
  int partial_test = 0;
  for (const SimulatedView& v : sim.test) partial_test += !v.complete();
  CHECK(partial_test == 1);  // round(0.5 * 2)
  SimulationSpec whole = spec;
  whole.partial_fraction = 0;
  CHECK(simulate(whole).train[0].complete());
}

TEST_CASE("lenses to 110 deg: boards reach the field stop, beyond it corners are missing", "[sim]") {
  SimulationSpec spec = kb_spec(380, kWide);
  spec.max_incidence_deg = 110;
  spec.partial_fraction = 0.5;  // partial views stick out of the visible area: past the stop, or the frame
  spec.n_images = 18;
  const Simulation sim = simulate(spec);
  double widest = 0;
  int stopped = 0;
  for (const SimulatedView& v : sim.train)
    for (size_t i = 0; i < v.present.size(); ++i) {
      const double theta = off_axis(to_camera(v.cam_from_board, spec.board.points[i])) / kDeg;
      if (v.present[i]) {
        CHECK(theta <= 110 + 1e-9);
        widest = std::max(widest, theta);
      } else {
        stopped += theta > 110;
      }
    }
  CHECK(widest > 104);
  CHECK(stopped > 0);
  // noise-free ideal pin-hole pixels exist only in front of the camera
  bool behind = false;
  for (const SimulatedView& v : sim.train)
    for (size_t i = 0; i < v.ideal.size(); ++i)
      if (v.present[i] && to_camera(v.cam_from_board, spec.board.points[i])[2] < 0) {
        behind = true;
        CHECK(std::isnan(v.ideal[i].x));
      }
  CHECK(behind);
}

TEST_CASE("truth.yaml gives the true lens back, missing corners included", "[sim]") {
  SimulationSpec spec = kb_spec(380, kWide);
  spec.max_incidence_deg = 108;
  spec.partial_fraction = 0.4;
  spec.tangential = {5e-4, -3e-4};
  spec.n_images = 6;
  spec.noise_px = 0.1;
  const Simulation sim = simulate(spec);
  const auto dir = std::filesystem::temp_directory_path() / ("decal-truelens-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "truth.yaml").string();
  write_truth(path, sim, "g");
  const Truth t = read_truth(path);
  const SimulationSpec& r = t.sim.spec;
  CHECK(r.lens == Lens::KannalaBrandt);
  CHECK(r.kb == spec.kb);
  CHECK(r.tangential == spec.tangential);
  CHECK(r.max_incidence_deg == 108);
  CHECK(r.partial_fraction == 0.4);
  CHECK(format_truth_yaml(t.sim, "g") == format_truth_yaml(sim, "g"));  // bit-exact, NaN included
  bool missing = false;
  for (size_t k = 0; k < sim.train.size(); ++k) {
    CHECK(t.sim.train[k].present == sim.train[k].present);
    missing |= !sim.train[k].complete();
  }
  CHECK(missing);
  const TrueLens a = spec.true_lens(), b = r.true_lens();
  for (double theta : {0.1, 1.0, 1.7, 1.88}) CHECK(*a.project(ray_at(theta, 2)) == *b.project(ray_at(theta, 2)));
  CHECK_FALSE(b.project(ray_at(1.9, 2)));  // 108.9 deg: beyond the stop
  // double-sphere's parameters too
  SimulationSpec ds = default_spec(Lens::DoubleSphere, 350, 1280, 800, make_uniform_board(10, 7, 30, "mm"));
  ds.ds_xi = -0.18;
  ds.ds_alpha = 0.59;
  ds.n_images = 3;
  ds.n_test_images = 0;
  write_truth(path, simulate(ds), "g");
  const SimulationSpec rd = read_truth(path).sim.spec;
  CHECK(rd.ds_xi == -0.18);
  CHECK(rd.ds_alpha == 0.59);
  std::filesystem::remove_all(dir);
}

TEST_CASE("wide-lens spec errors are input errors", "[sim]") {
  auto fails = [](const SimulationSpec& s, const char* what) {
    CHECK_THROWS_WITH(simulate(s), Catch::Contains(what));
  };
  SimulationSpec s = kb_spec(380);
  s.kb = {-10, 0, 0, 0};  // 1 - 30 t^2 = 0 at 10.5 deg
  fails(s, "stops growing");
  s = kb_spec(380);
  s.distortion_centre = {600, 400};
  fails(s, "centred on the principal point");
  s = kb_spec(380);
  s.tangential = {0.2, 0};
  fails(s, "tangential");
  s = kb_spec(380);
  s.partial_fraction = 1.5;
  fails(s, "partial");
  s = kb_spec(380);
  s.max_incidence_deg = 200;
  fails(s, "maximum incidence");
  s = default_spec(Lens::DoubleSphere, 350, 1280, 800, make_uniform_board(10, 7, 30, "mm"));
  s.ds_alpha = 1.5;
  fails(s, "double-sphere");
  s = default_spec(Lens::Stereographic, 350, 1280, 800, make_uniform_board(10, 7, 30, "mm"));
  s.kb = {0.1, 0, 0, 0};
  fails(s, "kannala-brandt coefficients for a stereographic");
}

TEST_CASE("decentred-fisheye: the non-radial step on the angle plane, round trips past 90 deg, truth.yaml",
          "[sim]") {
  // at zero decentring and prism it is the kannala-brandt lens
  TrueLens d = kb_lens(380, kWide);
  d.lens = Lens::DecentredFisheye;
  const TrueLens k = kb_lens(380, kWide);
  for (double theta : {0.0, 0.4, 1.2, 1.9, 2.3}) CHECK(cv::norm(*d.project(ray_at(theta, 0.8)) - *k.project(ray_at(theta, 0.8))) < 1e-9);
  // the step: v = theta (cos phi, sin phi), v' = v + (2 p1 a b + p2 (r^2 + 2 a^2) + s1 r^2 + s2 r^4,
  // p1 (r^2 + 2 b^2) + 2 p2 a b + s3 r^2 + s4 r^4), then m = theta_d(|v'|) v' / |v'|
  d.decentring = {6e-4, -4e-4};
  d.thin_prism = {8e-4, -1e-4, -6e-4, 1e-4};
  const double theta = 1.6, phi = 2.2, a = theta * std::cos(phi), b = theta * std::sin(phi), r2 = theta * theta;
  const cv::Point2d w(a + 2 * 6e-4 * a * b - 4e-4 * (r2 + 2 * a * a) + 8e-4 * r2 - 1e-4 * r2 * r2,
                      b + 6e-4 * (r2 + 2 * b * b) - 2 * 4e-4 * a * b - 6e-4 * r2 + 1e-4 * r2 * r2);
  const double tw = std::hypot(w.x, w.y), s = kb_theta_d(kWide, tw) / tw;
  const cv::Point2d want(d.cx + d.fx * w.x * s, d.cy + d.fy * w.y * s);
  CHECK(cv::norm(*d.project(ray_at(theta, phi)) - want) < 1e-9);
  check_round_trip(d, 2.2);

  SimulationSpec spec = default_spec(Lens::DecentredFisheye, 380, 1280, 800, make_uniform_board(10, 7, 30, "mm"));
  spec.kb = kWide;
  spec.decentring = d.decentring;
  spec.thin_prism = d.thin_prism;
  spec.max_incidence_deg = 105;
  spec.n_images = 3;
  spec.n_test_images = 0;
  const Simulation sim = simulate(spec);
  const auto dir = std::filesystem::temp_directory_path() / ("decal-decentred-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "truth.yaml").string();
  write_truth(path, sim, "g");
  const Truth t = read_truth(path);
  std::filesystem::remove_all(dir);
  CHECK(t.sim.spec.lens == Lens::DecentredFisheye);
  CHECK(t.sim.spec.kb == spec.kb);
  CHECK(t.sim.spec.decentring == spec.decentring);
  CHECK(t.sim.spec.thin_prism == spec.thin_prism);
  CHECK(format_truth_yaml(t.sim, "g") == format_truth_yaml(sim, "g"));
  // only that lens takes them
  SimulationSpec bad = kb_spec(380, kWide);
  bad.thin_prism = {1e-3, 0, 0, 0};
  CHECK_THROWS_AS(simulate(bad), InputError);
}

// Rig calibration (core/rig/): frame pairing by mrcal's naming rule, the robust start of the
// extrinsics, the joint least squares' Jacobians against central differences, and recovery
// of known extrinsics on a synthetic three-camera rig: a frame seen by one camera only, and
// camera 2 sharing frames with camera 1 only (placed through it).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/io/corners_io.h"
#include "core/rig/calibrate_rig.h"
#include "core/rig/epipolar.h"
#include "core/rig/rig_frames.h"
#include "core/rig/rig_solve.h"
#include "core/rig/rig_start.h"
#include "core/rig/rig_yaml.h"
#include "support/zhang_synthetic.h"

using namespace decal;

namespace {

// Noise-free recovery: round-off and the LM's stopping rule only.
constexpr double kExactRotationDeg = 1e-6, kExactTranslationMm = 1e-5;
// 0.2 px noise, 5-12 views per camera: the extrinsics' 1-sigma is about 0.1 deg and 1 mm here
// (a rotation trades with the principal points); the errors must be within 4 sigma and these.
constexpr double kNoisyRotationDeg = 0.5, kNoisyTranslationMm = 2.5, kSigmas = 4.0;
constexpr double kJacobianTolerance = 1e-5;

double angle_deg(const Pose& a, const Pose& b) { return cv::norm(compose(a, inverse(b)).rvec) * 180 / M_PI; }

Calibration camera(double fx, double cx, double k1, double k2) {
  Calibration c;
  c.camera.K = cv::Matx33d(fx, 0, cx, 0, fx * 1.002, 245, 0, 0, 1);
  c.camera.distortion = std::shared_ptr<DistortionModel>(make_distortion_model("poly-r2-r4", {k1, k2}));
  c.camera.image_width = 640;
  c.camera.image_height = 480;
  return c;
}

struct SyntheticRig {
  Board board = make_uniform_board(10, 8, 30.0, "mm");
  std::vector<Calibration> truth;
  std::vector<Pose> cam_from_ref;
  std::vector<Pose> ref_from_board;
  RigViews views;
};

// Cameras: 0 (reference), 1 about 100 mm to the right of 0, 2 about 100 mm right of 1.
// Frames 0..13: cam0 sees 0-7 and 12 (12 alone), cam1 0-11, cam2 8-11 and 13 (13 alone):
// cameras 0 and 2 share no frame.
SyntheticRig make_rig(double noise_px, unsigned seed) {
  SyntheticRig s;
  s.truth = {camera(520, 318, -0.25, 0.08), camera(540, 325, -0.2, 0.05), camera(505, 330, -0.3, 0.1)};
  s.cam_from_ref = {Pose{}, Pose{{0.01, -0.03, 0.004}, {-100, 2, 1.5}}, Pose{{-0.02, 0.05, 0.01}, {-205, -1, 4}}};
  s.ref_from_board = test::synthetic_poses(14, seed);
  // Shift the boards right so that every camera sees them near its centre.
  for (auto& p : s.ref_from_board) p.tvec[0] += 100;
  const std::vector<std::vector<int>> sees = {{0, 1, 2, 3, 4, 5, 6, 7, 12}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, {8, 9, 10, 11, 13}};
  std::mt19937 rng(seed + 7);
  std::vector<Observations> cams(3);
  for (int c = 0; c < 3; ++c) {
    cams[c].width = 10;
    cams[c].height = 8;
    for (int f : sees[c]) {
      View v;
      char name[32];
      std::snprintf(name, sizeof name, "cam%d_%02d.png", c, f + 1);
      v.name = name;
      const Pose C = compose(s.cam_from_ref[c], s.ref_from_board[f]);
      for (const auto& P : s.board.points) {
        const auto q = s.truth[c].project_board(C, P);
        REQUIRE(q);
        v.points.push_back(*q + cv::Point2d(noise_px * test::gauss(rng), noise_px * test::gauss(rng)));
        v.weights.push_back(1.0);
      }
      cams[c].views.push_back(v);
    }
  }
  s.views = assign_frames({"cam0", "cam1", "cam2"}, cams);
  return s;
}

RigCalibrateOptions zhang_options() {
  RigCalibrateOptions o;
  CalibrateOptions c;
  c.method = "zhang";
  c.model = "poly-r2-r4";
  o.cameras.assign(3, c);
  o.image_sizes.assign(3, cv::Size(640, 480));
  return o;
}

}  // namespace

TEST_CASE("rig frames: mrcal's prefix NUMBER suffix rule pairs equal numbers", "[rig]") {
  Observations all;
  for (const char* n : {"left01.jpg", "left02.jpg", "left11.jpg", "right01.jpg", "right02.jpg", "right12.jpg"}) {
    View v;
    v.name = n;
    v.points.assign(4, {});
    v.weights.assign(4, 1.0);
    all.views.push_back(v);
  }
  const auto cams = split_by_globs(all, {"left*.jpg", "right*.jpg"});
  REQUIRE(cams[0].views.size() == 3);
  const RigViews rv = assign_frames({"left", "right"}, cams);
  REQUIRE(rv.frame_ids == std::vector<std::string>{"1", "2", "11", "12"});
  CHECK(rv.view_at(0, 0) == 0);
  CHECK(rv.view_at(1, 0) == 0);
  CHECK(rv.view_at(0, 3) == -1);  // frame 12: right only
  CHECK(rv.view_at(1, 2) == -1);  // frame 11: left only
  CHECK_THROWS_WITH(split_by_globs(all, {"left*.jpg", "top*.jpg"}), Catch::Contains("top*.jpg") && Catch::Contains("matches no image"));
  CHECK_THROWS_WITH(split_by_globs(all, {"left*.jpg", "*01.jpg"}), Catch::Contains("left01.jpg") && Catch::Contains("too"));
  // No number shared: nothing pairs.
  Observations a = cams[0], b;
  b.views = {cams[1].views[2]};
  b.views.push_back(cams[1].views[2]);
  b.views[1].name = "right13.jpg";
  CHECK_THROWS_WITH(assign_frames({"left", "right"}, {a, b}), Catch::Contains("pair no images"));
  // Two images of one camera with one number.
  Observations d = cams[0];
  d.views[1].name = "left001.jpg";
  CHECK_THROWS_WITH(assign_frames({"left", "right"}, {d, cams[1]}), Catch::Contains("same frame number 1"));
}

TEST_CASE("rig start: chordal L1 rotation mean and median translation ignore a bad frame", "[rig]") {
  const Pose truth{{0.1, -0.2, 0.05}, {-80, 1, 2}};
  std::vector<Pose> rel;
  for (int i = 0; i < 6; ++i) {
    Pose p = truth;
    p.rvec += cv::Vec3d(1e-4 * (i - 2.5), 0, 0);
    p.tvec += cv::Vec3d(0.01 * (i - 2.5), 0, 0);
    rel.push_back(p);
  }
  rel.push_back(Pose{{0.6, 0.3, -0.4}, {40, 30, 10}});  // a frame whose board pose failed
  const Pose m = average_poses(rel);
  CHECK(angle_deg(m, truth) < 0.01);
  CHECK(cv::norm(m.tvec - truth.tvec) < 0.05);
}

TEST_CASE("rig solve: analytic Jacobians match central differences", "[rig]") {
  const SyntheticRig s = make_rig(0.2, 3);
  RigUnknowns u;
  for (int c = 0; c < 3; ++c) {
    u.K.push_back(s.truth[c].camera.K * 1.0);
    u.K.back()(0, 0) += 3;
    u.models.push_back(s.truth[c].camera.distortion);
  }
  u.cam_from_ref = s.cam_from_ref;
  u.cam_from_ref[1].rvec += cv::Vec3d(0.002, -0.001, 0.003);
  u.cam_from_ref[2].tvec += cv::Vec3d(1, -2, 3);
  u.ref_from_board = s.ref_from_board;
  u.warp = BoardWarp::for_board(s.board);
  u.warp.kx = 0.3;
  u.warp.ky = -0.2;
  u.refine_warp = true;
  for (int reference : {0, 1}) {
    RigUnknowns r = u;
    if (reference == 1) {
      // Re-express everything relative to camera 1.
      const Pose E1 = u.cam_from_ref[1];
      for (auto& E : r.cam_from_ref) E = compose(E, inverse(E1));
      for (auto& B : r.ref_from_board) B = compose(E1, B);
    }
    const RigProblem p(s.board, s.views, r, reference, {false, true, false}, {true, true, true});
    CHECK(block_arrow_jacobian_error(p.problem(), p.shared(), p.blocks()) < kJacobianTolerance);
  }
  // A pixel-domain model about a free centre (the decoupled method's division).
  RigUnknowns d = u;
  for (int c = 0; c < 3; ++c) {
    auto m = make_distortion_model("division", {-2e-7}, DistortionModel::Domain::Pixel, cv::Point2d(322, 241));
    d.models[c] = std::shared_ptr<DistortionModel>(std::move(m));
  }
  {
    const RigProblem p(s.board, s.views, d, 0, {false, false, false}, {true, true, true}, {true, false, true});
    CHECK(block_arrow_jacobian_error(p.problem(), p.shared(), p.blocks()) < kJacobianTolerance);
  }
}

TEST_CASE("rig calibration recovers known extrinsics, camera 2 through camera 1", "[rig]") {
  for (double noise : {0.0, 0.2}) {
    INFO("noise " << noise);
    const SyntheticRig s = make_rig(noise, 11);
    RigCalibrateOptions o = zhang_options();
    o.reject_outliers = noise > 0;
    const Rig rig = calibrate_rig(s.board, s.views, o);
    REQUIRE(rig.cameras.size() == 3);
    const double rot_tol = noise > 0 ? kNoisyRotationDeg : kExactRotationDeg;
    const double t_tol = noise > 0 ? kNoisyTranslationMm : kExactTranslationMm;
    for (int c = 1; c < 3; ++c) {
      INFO("camera " << c);
      const double rot_err = angle_deg(rig.cameras[c].cam_from_ref, s.cam_from_ref[c]);
      const double t_err = cv::norm(rig.cameras[c].cam_from_ref.tvec - s.cam_from_ref[c].tvec);
      CHECK(rot_err < rot_tol);
      CHECK(t_err < t_tol);
      REQUIRE(rig.cameras[c].extrinsics_sigma);
      if (noise > 0) {
        // The errors agree with the joint solve's own 1-sigma, which is not vanishing.
        const cv::Vec2d sigma = *rig.cameras[c].extrinsics_sigma;
        INFO("sigma " << sigma[0] << " deg, " << sigma[1] << " mm; errors " << rot_err << " deg, " << t_err << " mm");
        CHECK(rot_err < kSigmas * sigma[0]);
        CHECK(t_err < kSigmas * sigma[1]);
        CHECK(sigma[1] > 0.05);
      }
    }
    for (int c = 0; c < 3; ++c) {
      CHECK(std::fabs(rig.cameras[c].calibration.camera.K(0, 0) - s.truth[c].camera.K(0, 0)) < (noise > 0 ? 2.0 : 1e-4));
      CHECK(rig.cameras[c].rms < (noise > 0 ? 0.35 : 1e-6));
    }
    CHECK(rig.frame_rms.size() == 14);
    // Epipolar error on the training frames: noise-free 0, noisy about the noise.
    const EpipolarError e = epipolar_error(rig, s.views);
    CHECK(e.rms_px < (noise > 0 ? 0.4 : 1e-6));
    // The YAML's pair keys: two cameras only.
    CHECK(format_rig_yaml(rig).find("P2:") == std::string::npos);
  }
}

TEST_CASE("rig epipolar error: zero on the truth, grows with a wrong rotation", "[rig]") {
  const SyntheticRig s = make_rig(0.0, 5);
  Rig rig;
  for (int c = 0; c < 3; ++c) {
    RigCamera cam;
    cam.calibration = s.truth[c];
    cam.cam_from_ref = s.cam_from_ref[c];
    rig.cameras.push_back(cam);
  }
  CHECK(epipolar_error(rig, s.views).rms_px < 1e-6);
  // 0.1 deg about the baseline-normal axis: ~0.9 px at f = 520.
  rig.cameras[1].cam_from_ref.rvec += cv::Vec3d(0.1 * M_PI / 180, 0, 0);
  const double e = epipolar_error(rig, s.views).rms_px;
  CHECK(e > 0.3);
  CHECK(e < 1.5);
}

TEST_CASE("rig calibration refuses a camera joined to no other and one with too few views", "[rig]") {
  SyntheticRig s = make_rig(0.0, 11);
  // Camera 2 with frame 14 only (the one nobody else sees): nothing shared, one view.
  RigViews cut = s.views;
  Observations& c2 = cut.cameras[2];
  c2.views = {c2.views.back()};
  cut.frame_of_view[2] = {13};
  RigCalibrateOptions o = zhang_options();
  CHECK_THROWS_WITH(calibrate_rig(s.board, cut, o), Catch::Contains("camera cam2: 1 view(s) (frames 14)"));
  o.fixed.resize(3);
  o.fixed[2] = s.truth[2];
  // With its intrinsics given, the one view is enough for the count; the graph refuses it.
  CHECK_THROWS_WITH(calibrate_rig(s.board, cut, o), Catch::Contains("camera cam2 shares no frame") && Catch::Contains("its frames: 14"));
  // A fixed calibration of another image size.
  o.fixed[2]->camera.image_width = 800;
  CHECK_THROWS_WITH(calibrate_rig(s.board, s.views, o), Catch::Contains("800x480"));
}

TEST_CASE("rig with fixed intrinsics keeps them and still finds the extrinsics", "[rig]") {
  const SyntheticRig s = make_rig(0.0, 11);
  RigCalibrateOptions o = zhang_options();
  o.reject_outliers = false;
  o.fixed.resize(3);
  o.fixed[1] = s.truth[1];
  const Rig rig = calibrate_rig(s.board, s.views, o);
  CHECK(rig.cameras[1].intrinsics_fixed);
  CHECK(rig.cameras[1].calibration.camera.K(0, 0) == s.truth[1].camera.K(0, 0));
  CHECK(cv::norm(rig.cameras[2].cam_from_ref.tvec - s.cam_from_ref[2].tvec) < kExactTranslationMm);
}

TEST_CASE("rig solve: Jacobians on OpenCV's stereo pairs, the default models, at the solution", "[rig]") {
  const Board board = make_uniform_board(9, 6, 25.0, "mm");
  const Observations all = read_corners_vnl(std::string(DECAL_SOURCE_DIR) + "/samples/opencv-stereo/corners.vnl", 9, 6);
  const RigViews rv = assign_frames({"left", "right"}, split_by_globs(all, {"left*.jpg", "right*.jpg"}));
  RigCalibrateOptions o;
  o.cameras.assign(2, CalibrateOptions{});
  o.cameras[0].model = o.cameras[1].model = kAutoModel;
  o.image_sizes.assign(2, cv::Size(640, 480));
  const Rig rig = calibrate_rig(board, rv, o);
  // Published: mrcal OPENCV8 83.180 mm, OpenCV joint 83.453 mm.
  CHECK(std::fabs(rig.baseline(1) - 83.3) < 0.4);
  RigUnknowns u;
  for (const auto& cam : rig.cameras) {
    u.K.push_back(cam.calibration.camera.K);
    u.models.push_back(cam.calibration.camera.distortion);
    u.cam_from_ref.push_back(cam.cam_from_ref);
    u.warp = cam.calibration.board_warp;
    u.refine_warp = true;
  }
  u.ref_from_board = rig.ref_from_board;
  const RigProblem p(board, rv, u, 0, {false, false}, {true, true}, {true, true});
  CHECK(block_arrow_jacobian_error(p.problem(), p.shared(), p.blocks()) < kJacobianTolerance);
}

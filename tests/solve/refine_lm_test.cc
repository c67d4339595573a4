// LM refinement: projection Jacobians against central differences (every model, both
// domains), recovery of a known camera from noisy synthetic views, poses-only mode.
#include <catch2/catch.hpp>


#include "core/camera/radial_poly.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/refine_lm.h"
#include "core/pinhole/zhang.h"
#include "support/zhang_synthetic.h"

using namespace decal;

namespace {
void check_projection_jacobians(const cv::Matx33d& K, DistortionModel* model, const Pose& pose, const cv::Point3d& P) {
  IntrinsicsJacobian Ja;
  Eigen::Matrix<double, 2, 6> Jp;
  const auto q = project_with_jacobians(K, model, pose, P, &Ja, &Jp);
  REQUIRE(q);
  const int np = model ? static_cast<int>(model->params().size()) : 0;
  REQUIRE(Ja.cols() == 5 + np + 2);
  auto proj = [&](const cv::Matx33d& K2, const DistortionModel* m2, const Pose& p2) {
    return *project_with_jacobians(K2, m2, p2, P, nullptr, nullptr);
  };
  // Intrinsics: fx fy cx cy skew
  const int kidx[5][2] = {{0, 0}, {1, 1}, {0, 2}, {1, 2}, {0, 1}};
  for (int c = 0; c < 5; ++c) {
    const double h = 1e-4;
    cv::Matx33d Kp = K, Km = K;
    Kp(kidx[c][0], kidx[c][1]) += h;
    Km(kidx[c][0], kidx[c][1]) -= h;
    const cv::Point2d num = (proj(Kp, model, pose) - proj(Km, model, pose)) / (2 * h);
    CHECK(Ja(0, c) == Approx(num.x).margin(1e-6));
    CHECK(Ja(1, c) == Approx(num.y).margin(1e-6));
  }
  for (int k = 0; k < np; ++k) {
    const auto p0 = model->params();
    const double h = 1e-3 * (p0[k] != 0.0 ? std::abs(p0[k]) : 1e-6);  // relative: pixel-domain k are tiny
    auto mp = model->clone(), mm = model->clone();
    auto pp = p0, pm = p0;
    pp[k] += h;
    pm[k] -= h;
    mp->set_params(pp);
    mm->set_params(pm);
    const cv::Point2d num = (proj(K, mp.get(), pose) - proj(K, mm.get(), pose)) / (2 * h);
    INFO("k " << k << " h " << h << " P " << P << " q " << *q);
    CHECK(Ja(0, 5 + k) == Approx(num.x).epsilon(1e-5).margin(1e-4));
    CHECK(Ja(1, 5 + k) == Approx(num.y).epsilon(1e-5).margin(1e-4));
  }
  if (model && model->has_centre())
    for (int c = 0; c < 2; ++c) {
      const double h = model->domain() == DistortionModel::Domain::Pixel ? 1e-4 : 1e-7;
      auto mp = model->clone(), mm = model->clone();
      mp->set_centre(model->centre() + cv::Point2d(c == 0 ? h : 0, c == 1 ? h : 0));
      mm->set_centre(model->centre() - cv::Point2d(c == 0 ? h : 0, c == 1 ? h : 0));
      const cv::Point2d num = (proj(K, mp.get(), pose) - proj(K, mm.get(), pose)) / (2 * h);
      CHECK(Ja(0, 5 + np + c) == Approx(num.x).epsilon(1e-6).margin(1e-5));
      CHECK(Ja(1, 5 + np + c) == Approx(num.y).epsilon(1e-6).margin(1e-5));
    }
  for (int c = 0; c < 6; ++c) {
    const double h = c < 3 ? 1e-7 : 1e-5;
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d[c] = h;
    const cv::Point2d a = proj(K, model, apply_pose_update(pose, d));
    d[c] = -h;
    const cv::Point2d num = (a - proj(K, model, apply_pose_update(pose, d))) / (2 * h);
    CHECK(Jp(0, c) == Approx(num.x).epsilon(1e-5).margin(1e-4));
    CHECK(Jp(1, c) == Approx(num.y).epsilon(1e-5).margin(1e-4));
  }
}
}  // namespace

TEST_CASE("LM projection Jacobians match central differences", "[zhang]") {
  const cv::Matx33d K(830, 0.2, 304, 0, 832, 206, 0, 0, 1);
  const auto poses = test::synthetic_poses(4, 3);
  const Board board = make_uniform_board(10, 8, 30.0, "mm");
  std::vector<std::unique_ptr<DistortionModel>> models;
  models.push_back(nullptr);
  models.push_back(make_distortion_model("poly-r2", {-0.2}));
  models.push_back(make_distortion_model("poly-r2-r4", {-0.23, 0.19}, DistortionModel::Domain::Normalized, {0.01, -0.02}));
  models.push_back(make_distortion_model("poly-r-r2", {-0.02, -0.16}, DistortionModel::Domain::Normalized, {0.01, -0.02}));
  models.push_back(make_distortion_model("opencv8", {-0.2, 0.1, 0.001, -0.002, 0.01, 0.05, 0.01, 0.002}));
  models.push_back(make_distortion_model("poly-r-r2", {-2.6e-5, -2.3e-7}, DistortionModel::Domain::Pixel, {310, 250}));
  models.push_back(make_distortion_model("poly-r2-r4", {-3e-7, 4e-13}, DistortionModel::Domain::Pixel, {310, 250}));
  // The decoupled method's Pixel-domain division model through the same chain (its
  // Jacobians come from the model, core/camera/division.h).
  models.push_back(make_distortion_model("division", {-0.3, 0.02}, DistortionModel::Domain::Pixel, {315, 245}));
  for (auto& m : models) {
    INFO((m ? m->name() + " " + to_string(m->domain()) : std::string("pin-hole")));
    for (size_t v = 0; v < poses.size(); ++v)
      for (int j : {0, 9, 35, 79}) check_projection_jacobians(K, m.get(), poses[v], board.points[j]);
  }
}

TEST_CASE("Zhang closed form plus LM recover a known camera from noisy views", "[zhang]") {
  Calibration truth;
  truth.camera.K = cv::Matx33d(800, 0.5, 322, 0, 805, 236, 0, 0, 1);
  truth.camera.distortion = make_distortion_model("poly-r2-r4", {-0.25, 0.12});
  const auto s = test::make_synthetic(truth, test::synthetic_poses(12, 11), 0.2, 5);
  const ZhangInit init = zhang_closed_form(s.board, s.obs);
  CHECK(init.K(0, 0) == Approx(800).epsilon(0.1));  // closed form ignores distortion
  auto model = make_distortion_model("poly-r2-r4");
  model->set_params(linear_distortion_guess(s.board, s.obs, init, *model, {0, 1}));
  cv::Matx33d K = init.K;
  auto poses = init.poses;
  const LmResult r = refine_lm(s.board, s.obs, K, model.get(), poses);
  CHECK(r.converged);
  // 960 corners with sigma 0.2 px: J ~ sigma^2 (2N - n_params) = 0.04 * (1920 - 81) ~ 73.6
  CHECK(r.final_cost == Approx(0.04 * (1920 - 81)).epsilon(0.15));
  CHECK(K(0, 0) == Approx(800).margin(2.0));
  CHECK(K(1, 1) == Approx(805).margin(2.0));
  CHECK(K(0, 2) == Approx(322).margin(2.0));
  CHECK(K(1, 2) == Approx(236).margin(2.0));
  CHECK(K(0, 1) == Approx(0.5).margin(0.5));
  CHECK(model->params()[0] == Approx(-0.25).margin(0.01));
  CHECK(model->params()[1] == Approx(0.12).margin(0.03));
  for (size_t v = 0; v < poses.size(); ++v) CHECK(cv::norm(poses[v].tvec - s.poses[v].tvec) < 3.0);
}

TEST_CASE("LM without noise converges to the truth and poses-only mode keeps K", "[zhang]") {
  Calibration truth;
  truth.camera.K = cv::Matx33d(600, 0.0, 330, 0, 600, 240, 0, 0, 1);
  truth.camera.distortion = make_distortion_model("poly-r-r2", {-0.03, -0.12});
  const auto s = test::make_synthetic(truth, test::synthetic_poses(6, 2), 0.0, 1);
  const ZhangInit init = zhang_closed_form(s.board, s.obs);
  auto model = make_distortion_model("poly-r-r2");
  model->set_params(linear_distortion_guess(s.board, s.obs, init, *model, {0, 1}));
  cv::Matx33d K = init.K;
  auto poses = init.poses;
  const LmResult r = refine_lm(s.board, s.obs, K, model.get(), poses);
  CHECK(r.final_cost < 1e-15);
  CHECK(K(0, 0) == Approx(600).margin(1e-6));
  CHECK(K(0, 1) == Approx(0).margin(1e-6));
  CHECK(model->params()[1] == Approx(-0.12).margin(1e-9));
  // Poses only, starting from perturbed poses, with the true camera.
  std::vector<Pose> p2 = s.poses;
  for (auto& p : p2) p.tvec += cv::Vec3d(3, -2, 10), p.rvec += cv::Vec3d(0.02, -0.01, 0.03);
  cv::Matx33d K2 = truth.camera.K;
  auto m2 = truth.camera.distortion->clone();
  LmOptions o;
  o.fix_intrinsics = true;
  refine_lm(s.board, s.obs, K2, m2.get(), p2, o);
  CHECK(K2 == truth.camera.K);
  CHECK(m2->params() == truth.camera.distortion->params());
  for (size_t v = 0; v < p2.size(); ++v) CHECK(cv::norm(p2[v].tvec - s.poses[v].tvec) < 1e-6);
}

TEST_CASE("LM refines a Pixel-domain model with its centre (the decoupled joint refinement)", "[zhang]") {
  Calibration truth;
  truth.camera.K = cv::Matx33d(700, 0, 322, 0, 702, 238, 0, 0, 1);
  truth.camera.distortion = make_distortion_model("division", {-0.25, 0.02}, DistortionModel::Domain::Pixel, {316, 246});
  const auto s = test::make_synthetic(truth, test::synthetic_poses(8, 6), 0.0, 1);
  cv::Matx33d K(690, 0, 318, 0, 695, 242, 0, 0, 1);
  auto model = make_distortion_model("division", {-0.22, 0.0}, DistortionModel::Domain::Pixel, {320, 240});
  auto poses = s.poses;
  for (auto& p : poses) p.tvec += cv::Vec3d(2, -1, 5);
  LmOptions o;
  o.refine_centre = true;
  o.fix_skew = true;
  const LmResult r = refine_lm(s.board, s.obs, K, model.get(), poses, o);
  CHECK(r.final_cost < 1e-12);
  CHECK(K(0, 0) == Approx(700).margin(1e-5));
  CHECK(K(1, 2) == Approx(238).margin(1e-5));
  CHECK(K(0, 1) == 0.0);
  CHECK(model->centre().x == Approx(316).margin(1e-5));
  CHECK(model->centre().y == Approx(246).margin(1e-5));
  CHECK(model->params()[0] == Approx(-0.25).margin(1e-8));
  CHECK(r.free_intrinsics.size() == 4 + 2 + 2);
}

TEST_CASE("LM refuses a start with a corner behind the camera and names it", "[zhang]") {
  Calibration truth;
  truth.camera.K = cv::Matx33d(600, 0.0, 330, 0, 600, 240, 0, 0, 1);
  const auto s = test::make_synthetic(truth, test::synthetic_poses(4, 3), 0.0, 1);
  cv::Matx33d K = truth.camera.K;
  std::vector<Pose> poses = s.poses;
  poses[2].tvec[2] = -poses[2].tvec[2];  // view 2's board behind the camera
  try {
    refine_lm(s.board, s.obs, K, nullptr, poses);
    FAIL("expected NumericalError");
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    CHECK(what.find("of view '" + s.obs.views[2].name + "'") != std::string::npos);
    CHECK(what.find("(row 0, column 0)") != std::string::npos);
  }
}

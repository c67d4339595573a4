// Paper 2 (Ma, Chen, Moore, "Flexible camera calibration using a new analytical radial
// undistortion formula", 2003) Table II on Zhang's MSR data (samples/zhang, 5 views x 256
// corners, board in inches): Zhang's closed form, the linear distortion guess, then LM on
// eq. 9, for each of the three radial models.
//
// Convention check: the paper's numbers are in Zhang's pixel coordinates, which are those of
// the data files (samples/zhang keeps them unchanged, and decal's (0,0) = centre of the
// top-left pixel is applied to them as they are). The match below to < 0.01 px in u0, v0
// shows there is no half-pixel offset between the two. decal's J is slightly below the
// paper's in all three rows (paper: fminunc with TolX = TolFun = 1e-5; decal iterates to
// a relative decrease of 1e-14), by 0.01 % - 0.013 %.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/io/corners_io.h"
#include "core/camera/radial_poly.h"
#include "core/camera/registry.h"
#include "core/solve/refine_lm.h"
#include "core/pinhole/zhang.h"
#include "support/zhang_data.h"

using namespace decal;

namespace {
struct Row {
  const char* model;
  double J, alpha, gamma, u0, beta, v0, k1, k2;
};
// Paper 2, Table II ("Microsoft Images"), models #1, #2, #3.
const Row kTable2[] = {
    {"poly-r2-r4", 144.88, 832.5010, 0.2046, 303.9584, 832.5309, 206.5879, -0.2286, 0.1903},
    {"poly-r2", 148.279, 830.7340, 0.2167, 303.9583, 830.7898, 206.5692, -0.1984, 0.0},
    {"poly-r-r2", 145.659, 833.6623, 0.2074, 303.9771, 833.6982, 206.5520, -0.0215, -0.1565},
};
}  // namespace

TEST_CASE("paper 2 Table II is reproduced on Zhang's data", "[zhang]") {
  const auto d = test::load_zhang_msr();
  const ZhangInit init = zhang_closed_form(d.board, d.obs);
  CHECK(init.conditioning > 1e-3);
  for (const Row& row : kTable2) {
    SECTION(row.model) {
      auto model = make_distortion_model(row.model);
      std::vector<int> free;
      for (size_t i = 0; i < model->params().size(); ++i) free.push_back(static_cast<int>(i));
      model->set_params(linear_distortion_guess(d.board, d.obs, init, *model, free));
      cv::Matx33d K = init.K;
      auto poses = init.poses;
      const LmResult r = refine_lm(d.board, d.obs, K, model.get(), poses);
      INFO(row.model << " J " << r.final_cost << " alpha " << K(0, 0) << " gamma " << K(0, 1) << " u0 " << K(0, 2)
                     << " beta " << K(1, 1) << " v0 " << K(1, 2) << " k1 " << model->params()[0]);
      CHECK(r.converged);
      CHECK(r.final_cost == Approx(row.J).epsilon(0.005));
      CHECK(K(0, 0) == Approx(row.alpha).margin(0.2));
      CHECK(K(1, 1) == Approx(row.beta).margin(0.2));
      CHECK(K(0, 2) == Approx(row.u0).margin(0.2));
      CHECK(K(1, 2) == Approx(row.v0).margin(0.2));
      CHECK(K(0, 1) == Approx(row.gamma).margin(0.02));
      CHECK(model->params()[0] == Approx(row.k1).epsilon(0.02));
      if (row.k2 != 0.0) CHECK(model->params()[1] == Approx(row.k2).epsilon(0.02));
      // J of eq. 9 is the sum over the 1280 points: RMS = sqrt(J / 1280) ~ 0.34 px.
      CHECK(std::sqrt(r.final_cost / 1280.0) == Approx(std::sqrt(row.J / 1280.0)).epsilon(0.003));
    }
  }
}

TEST_CASE("Zhang's own poly-r2-r4 result on his data", "[zhang]") {
  // MSR completecalibration.txt: alpha 832.5, gamma 0.204494, beta 832.53, u0 303.959,
  // v0 206.585, k1 -0.228601, k2 0.190353 (samples/zhang/README.md).
  const auto d = test::load_zhang_msr();
  const ZhangInit init = zhang_closed_form(d.board, d.obs);
  auto model = make_distortion_model("poly-r2-r4");
  model->set_params(linear_distortion_guess(d.board, d.obs, init, *model, {0, 1}));
  cv::Matx33d K = init.K;
  auto poses = init.poses;
  refine_lm(d.board, d.obs, K, model.get(), poses);
  CHECK(K(0, 0) == Approx(832.5).margin(0.05));
  CHECK(K(1, 1) == Approx(832.53).margin(0.05));
  CHECK(K(0, 1) == Approx(0.204494).margin(0.002));
  CHECK(K(0, 2) == Approx(303.959).margin(0.01));
  CHECK(K(1, 2) == Approx(206.585).margin(0.01));
  CHECK(model->params()[0] == Approx(-0.228601).epsilon(0.001));
  CHECK(model->params()[1] == Approx(0.190353).epsilon(0.002));
  // View 1 translation (Zhang: -3.840, 3.652, 12.791 inch).
  CHECK(poses[0].tvec[0] == Approx(-3.840).margin(0.01));
  CHECK(poses[0].tvec[1] == Approx(3.652).margin(0.01));
  CHECK(poses[0].tvec[2] == Approx(12.791).margin(0.01));
}

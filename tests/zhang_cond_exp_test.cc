#include <catch2/catch.hpp>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include "core/zhang.h"
#include "zhang_synthetic.h"
using namespace decal;
static Pose pose(double rx, double ry, double rz, double z) {
  Pose p; p.rvec = cv::Vec3d(rx, ry, rz); cv::Matx33d R; cv::Rodrigues(p.rvec, R);
  p.tvec = cv::Vec3d(0, 0, z) - R * cv::Vec3d(135, 105, 0); return p;
}
TEST_CASE("cond exp", "[zexp]") {
  Calibration cam; cam.K = cv::Matx33d(800, 1.5, 322, 0, 790, 236, 0, 0, 1);
  std::vector<std::vector<Pose>> sets = {
    {pose(0.3, 0.1, 0, 600), pose(0.3, 0.1, 0, 750), pose(-0.2, 0.35, 0.1, 600)},
    {pose(0, 0, 0, 600), pose(0, 0, 0.5, 650), pose(0, 0, -0.4, 700), pose(0, 0, 1, 500)},
    {pose(0.3, 0.1, 0, 600), pose(-0.2, 0.35, 0.1, 600), pose(0.0, -0.3, 0.1, 600)},
    {pose(0.1, 0.03, 0, 600), pose(-0.07, 0.1, 0.1, 600), pose(0.0, -0.1, 0.1, 600)},
    test::synthetic_poses(5, 1)};
  for (double noise : {0.0, 0.1, 0.5, 1.0})
  for (auto& ps : sets) {
    auto s = test::make_synthetic(cam, ps, noise, 3);
    try { auto z = zhang_closed_form(s.board, s.obs); 
      std::printf("noise %g gap %g cond %g  K %g %g %g\n", noise, z.null_gap, z.conditioning, z.K(0,0), z.K(1,1), z.K(0,1));
      for (auto& H : z.homographies) { auto l = vanishing_line(H, cv::Matx33d::eye()); (void)l; }
    } catch (std::exception& e) { std::printf("noise %g threw %s\n", noise, e.what()); }
  }
}
#include "zhang_data.h"
TEST_CASE("cond zhang", "[zexp]") {
  auto d = test::load_zhang_msr();
  auto z = zhang_closed_form(d.board, d.obs);
  std::printf("zhang gap %g cond %g\n", z.null_gap, z.conditioning);
  for (int drop = 0; drop < 5; ++drop) { auto o = d.obs; o.views.erase(o.views.begin()+drop); o.views.erase(o.views.begin()+(drop%4));
    try { auto z3 = zhang_closed_form(d.board, o); std::printf("3 views gap %g cond %g K %g %g\n", z3.null_gap, z3.conditioning, z3.K(0,0), z3.K(1,1)); } catch (std::exception& e) { std::printf("%s\n", e.what()); } }
}

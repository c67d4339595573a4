// Tests of validate/: the projection difference on mrcal models (its math alone is in
// tests/calibrate/projection_diff_test.cc), the default lens model choice, the report and
// the mrcal plumbing.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/board.h"
#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "validate/diff_plot.h"
#include "core/calibrate/implied_rotation.h"
#include "validate/lensmodel_choice.h"
#include "validate/mrcal_fit.h"
#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"
#include "validate/projector.h"
#include "validate/validate.h"

using namespace decal;
using namespace decal::validate;

namespace {

// A 640x480 OPENCV8 model with strong distortion (values of a real narrow lens + k4..k6).
std::string opencv8_model_text(double fx = 536.1, double fy = 536.3, double cx = 342.4, double cy = 235.6) {
  std::ostringstream s;
  s.precision(17);
  s << "{ 'lensmodel': 'LENSMODEL_OPENCV8', 'intrinsics': [" << fx << ", " << fy << ", " << cx << ", " << cy
    << ", -0.26, -0.04, 0.0018, -0.0003, 0.25, 0.01, -0.02, 0.03 ], 'extrinsics': [0,0,0,0,0,0],"
       " 'imagersize': [640, 480] }\n";
  return s.str();
}

Calibration pinhole(double f, cv::Size size = {640, 480}) {
  Calibration c;
  c.camera.image_width = size.width;
  c.camera.image_height = size.height;
  c.camera.K = cv::Matx33d(f, 0, (size.width - 1) / 2.0, 0, f, (size.height - 1) / 2.0, 0, 0, 1);
  return c;
}

// base seen through a rotation: project(v) = base.project(R v), unproject(q) = R^T base.unproject(q).
class RotatedProjector : public Projector {
 public:
  RotatedProjector(const Projector& base, const cv::Matx33d& R) : base_(base), R_(R) {}
  std::optional<cv::Point2d> project(const cv::Vec3d& v) const override { return base_.project(R_ * v); }
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const override {
    auto v = base_.unproject(q);
    if (!v) return v;
    return R_.t() * *v;
  }
  cv::Size imager_size() const override { return base_.imager_size(); }
  std::string lensmodel() const override { return "rotated " + base_.lensmodel(); }
  cv::Vec4d fxycxy() const override { return base_.fxycxy(); }

 private:
  const Projector& base_;
  cv::Matx33d R_;
};

cv::Matx33d rotation(const cv::Vec3d& axis, double deg) {
  cv::Matx33d R;
  cv::Rodrigues(cv::normalize(axis) * (deg * CV_PI / 180.0), R);
  return R;
}

}  // namespace

TEST_CASE("identical models differ by less than 1e-6 px", "[validate]") {
  const auto m = make_mrcal_projector(opencv8_model_text(), "test");
  const DiffGrid d = projection_diff(*m, *m);
  const DiffStats s = diff_stats(d);
  CHECK(s.cells == 60 * 45);
  CHECK(s.rms < 1e-6);
  CHECK(s.max < 1e-6);
  CHECK(d.fit_cells > 100);  // the focus circle of radius 480/6 = 80 px holds ~ pi 80^2 / 10.8^2 cells

  const auto p = make_decal_projector(pinhole(500));
  CHECK(diff_stats(projection_diff(*p, *p)).max < 1e-6);
}

TEST_CASE("a model rotated by 1 deg: zero after the implied rotation, the rotation's size without", "[validate]") {
  const auto m = make_mrcal_projector(opencv8_model_text(), "test");
  const cv::Matx33d R = rotation({0.2, 1.0, 0.1}, 1.0);
  const RotatedProjector rotated(*m, R);
  const DiffGrid d = projection_diff(*m, rotated);
  CHECK(diff_stats(d).max < 1e-3);
  CHECK(d.rotation_deg() == Approx(1.0).epsilon(1e-6));

  // Without the fit: at the principal point the shift is the rotation's pixel size,
  // about f * tan(1 deg) ~= 9.4 px.
  DiffOptions raw;
  raw.intrinsics_only = true;
  const DiffGrid r = projection_diff(*m, rotated, raw);
  const DiffStats rs = diff_stats(r);
  CHECK(rs.rms > 5.0);
  const cv::Point2d c(342.4, 235.6);
  const auto v = m->unproject(c);
  REQUIRE(v);
  const auto q1 = m->project(R.t() * *v);
  REQUIRE(q1);
  CHECK(cv::norm(*q1 - c) == Approx(536.2 * std::tan(CV_PI / 180)).epsilon(0.02));
}

TEST_CASE("default splined lens model covers the imager", "[validate]") {
  // LENSMODEL_STEREOGRAPHIC: u = (q - c) / f exactly, so the needed u is known in closed form.
  const std::string text =
      "{ 'lensmodel': 'LENSMODEL_STEREOGRAPHIC', 'intrinsics': [400, 400, 319.5, 239.5],"
      " 'extrinsics': [0,0,0,0,0,0], 'imagersize': [640, 480] }";
  const auto m = make_mrcal_projector(text, "stereo");
  const double need = std::max(319.5, 239.5 * 13.0 / 9.0) / 400.0;
  CHECK(splined_fov_x_deg_covering(*m) == Approx(4 * std::atan(need / 2) * 180 / CV_PI).epsilon(1e-9));
  const int fov = static_cast<int>(std::ceil(4 * std::atan(need / 2) * 180 / CV_PI)) + 2;
  CHECK(default_mrcal_lensmodel(*m) ==
        "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=" + std::to_string(fov));
}

TEST_CASE("mrcal models are read, bad ones rejected", "[validate]") {
  const auto m = make_mrcal_projector(opencv8_model_text(), "test");
  CHECK(m->lensmodel() == "LENSMODEL_OPENCV8");
  CHECK(m->imager_size() == cv::Size(640, 480));
  CHECK(m->fxycxy()[0] == 536.1);
  // OPENCV8 projection = cv::projectPoints with the same coefficients.
  const cv::Matx33d K(536.1, 0, 342.4, 0, 536.3, 235.6, 0, 0, 1);
  const std::vector<double> D = {-0.26, -0.04, 0.0018, -0.0003, 0.25, 0.01, -0.02, 0.03};
  std::vector<cv::Point3d> X = {{0.1, -0.2, 1.0}, {-0.4, 0.3, 1.0}, {0, 0, 1}};
  std::vector<cv::Point2d> q;
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, q);
  for (size_t i = 0; i < X.size(); ++i) {
    const auto p = m->project({X[i].x, X[i].y, X[i].z});
    REQUIRE(p);
    CHECK(cv::norm(*p - q[i]) < 1e-9);
    const auto v = m->unproject(*p);
    REQUIRE(v);
    CHECK(cv::norm(*v - cv::normalize(cv::Vec3d(X[i].x, X[i].y, X[i].z))) < 1e-8);
  }
  CHECK_FALSE(m->project({0, 0, -1}));  // a pin-hole model cannot project behind the camera
  CHECK_THROWS_AS(make_mrcal_projector("{ 'lensmodel': 'LENSMODEL_NOPE' }", "bad"), InputError);
  // libmrcal's own complaint ends up in the one-line message
  CHECK_THROWS_WITH(make_mrcal_projector("{ 'lensmodel': 'LENSMODEL_NOPE' }", "bad"), Catch::Contains("LENSMODEL_NOPE"));
}

TEST_CASE("missing mrcal and non-uniform boards are input errors", "[validate]") {
  MrcalRunRequest req;
  req.board = make_uniform_board(3, 3, 10, "mm");
  req.image_size = {640, 480};
  req.lensmodel = "LENSMODEL_OPENCV4";
  req.focal_px = 500;
  MrcalTools tools;
  tools.calibrate = "/nonexistent/mrcal-calibrate-cameras";
  CHECK_THROWS_AS(run_mrcal_calibrate(req, tools), InputError);
  req.board.spacing = 0;  // as from --object-points
  CHECK_THROWS_WITH(run_mrcal_calibrate(req, MrcalTools{}), Catch::Contains("--object-points"));
}

TEST_CASE("the report carries every key validate documents", "[validate]") {
  ValidationResult r;
  r.mrcal_lensmodel = "LENSMODEL_OPENCV8";
  r.imager.rms = 0.25;
  r.imager.max = std::numeric_limits<double>::quiet_NaN();
  r.observed.rms = 0.125;
  r.calib_fxycxy = {500, 501, 320, 240};
  r.mrcal_fxycxy = {499, 500.5, 321, 239};
  r.mrcal_calobject_warp_mm = cv::Vec2d(0.02, -0.175);
  r.notes = {"a \"quoted\"\nnote"};
  r.pass = true;
  const nlohmann::json json = nlohmann::json::parse(format_validation_json(r));
  for (const char* key : {"imager_diff_rms_px", "imager_diff_max_px", "observed_diff_rms_px", "observed_diff_max_px",
                          "decal_rms_px", "mrcal_rms_px", "mrcal_lensmodel", "delta_fx", "delta_fy", "delta_cx",
                          "delta_cy", "tolerance_px", "verdict"})
    CHECK(json.contains(key));
  CHECK(json["delta_cx"] == -1.0);
  CHECK(json["delta_fy"] == 0.5);
  CHECK(json["verdict"] == "pass");
  CHECK(json["decal_rms_px"].is_null());
  CHECK(json["imager_diff_max_px"].is_null());  // not finite: null, as JSON has no NaN
  CHECK(json["mrcal_calobject_warp_mm"] == nlohmann::json::array({0.02, -0.175}));
  CHECK(json["notes"][0] == "a \"quoted\"\nnote");
  CHECK(summary_line(r).find("PASS") != std::string::npos);
  CHECK(summary_line(r).find("mrcal board bow 0.18 mm") != std::string::npos);
}

TEST_CASE("mrcal's length unit is told from its object spacing against the board's", "[validate]") {
  const Board mm = make_uniform_board(9, 6, 25, "mm");
  REQUIRE(metres_per_model_unit(25, mm));
  CHECK(*metres_per_model_unit(25, mm) == 0.001);      // solved with --object-spacing 25: mm
  CHECK(*metres_per_model_unit(0.025, mm) == 1.0);     // metres, as decal runs mrcal
  CHECK(*metres_per_model_unit(2.5, mm) == 0.01);      // cm
  CHECK(*metres_per_model_unit(0.9843, mm) == 0.0254);  // inches
  CHECK(*metres_per_model_unit(24.4, mm) == 0.001);    // a slightly different spacing given: still mm
  CHECK_FALSE(metres_per_model_unit(250, mm));         // 0.1 mm units: matches no unit
  CHECK_FALSE(metres_per_model_unit(0, mm));
  Board points = make_uniform_board(9, 6, 1, "in");
  points.spacing = 0;  // as from --object-points: measured by the first two corners
  CHECK(*metres_per_model_unit(25.4, points) == 0.001);
}

TEST_CASE("decal's native opencv8 model from YAML equals mrcal's OPENCV8 with the same numbers", "[validate]") {
  // Cross-checks Calibration::project/unproject (through the YAML reader) against
  // mrcal_project/mrcal_unproject: same model, so the difference is numerical noise.
  Calibration cal = pinhole(536.1);
  cal.camera.K = cv::Matx33d(536.1, 0, 342.4, 0, 536.3, 235.6, 0, 0, 1);
  cal.method = "zhang";
  cal.board_width = 9;
  cal.board_height = 6;
  cal.square_size = 25;
  cal.opencv8 = {-0.26, -0.04, 0.0018, -0.0003, 0.25, 0.01, -0.02, 0.03};
  cal.camera.distortion = make_distortion_model("opencv8", cal.opencv8);
  cal.rms = 0.25;
  cal.image_names = {"left01.jpg"};
  cal.poses = {Pose{{0.1, 0.2, 0.0}, {-0.1, -0.05, 0.5}}};
  cal.per_view_rms = {0.25};
  char dir[] = "/tmp/decal-validate-yaml-XXXXXX";
  REQUIRE(::mkdtemp(dir));
  const std::string path = std::string(dir) + "/cal.yaml";
  write_calibration_yaml(path, cal);
  const LoadedModel m0 = load_model(path);
  std::remove(path.c_str());
  ::rmdir(dir);
  CHECK_FALSE(m0.is_cameramodel);
  REQUIRE(m0.reprojection_rms_px);
  CHECK(*m0.reprojection_rms_px == 0.25);
  CHECK(m0.projector->lensmodel() == "decal:opencv8");
  const auto m1 = make_mrcal_projector(opencv8_model_text(), "mrcal");
  const DiffGrid d = projection_diff(*m0.projector, *m1);
  const DiffStats s = diff_stats(d);
  CHECK(s.cells > 0.95 * 60 * 45);
  CHECK(s.max < 1e-6);
}

TEST_CASE("heat map shows the difference where it is", "[validate]") {
  // 1 % focal change: zero difference at the centre, 0.01 |q - c| ~= 4 px at the corners.
  const auto m0 = make_decal_projector(pinhole(500));
  const auto m1 = make_decal_projector(pinhole(505));
  const DiffGrid d = projection_diff(*m0, *m1);
  char dir[] = "/tmp/decal-validate-png-XXXXXX";
  REQUIRE(::mkdtemp(dir));
  const std::string path = std::string(dir) + "/diff.png";
  DiffPlotOptions o;
  o.vmax_px = 4.0;
  o.title = "test";
  write_diff_heatmap(path, d, ObservedRegion{}, o);
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  std::remove(path.c_str());
  ::rmdir(dir);
  REQUIRE(!img.empty());
  CHECK(img.cols > 640);
  CHECK(img.rows > 480);
  cv::Mat lut_in(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) lut_in.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::applyColorMap(lut_in, lut, cv::COLORMAP_TURBO);
  // The imager is drawn at scale 1 from the heat map area's corner.
  const cv::Rect area = diff_heatmap_area(d, o);
  CHECK(area.size() == cv::Size(640, 480));
  auto at = [&](int x, int y) { return img.at<cv::Vec3b>(area.y + y, area.x + x); };
  // The colour-map index whose colour is nearest to a pixel's.
  auto index_of = [&](cv::Vec3b c) {
    int best = 0;
    double bd = 1e9;
    for (int i = 0; i < 256; ++i) {
      const double dd = cv::norm(cv::Vec3d(lut.at<cv::Vec3b>(0, i)) - cv::Vec3d(c));
      if (dd < bd) bd = dd, best = i;
    }
    return best;
  };
  // Centre: ~0 (bilinear between grid nodes ~5 px away: <= 0.06 px -> index <= 4).
  CHECK(index_of(at(320, 240)) <= 4);
  // (20, 20): 0.01 * |(20,20) - (319.5,239.5)| = 3.71 px -> index 237 of 255.
  CHECK(std::abs(index_of(at(20, 20)) - 237) <= 3);
  // The colour bar's top is the saturated colour.
  CHECK(index_of(img.at<cv::Vec3b>(area.y + 1, area.x + 640 + 20 + 12)) >= 250);
  CHECK(nice_ceiling(1.78) == 2.0);
  CHECK(nice_ceiling(0.13) == Approx(0.2));
  CHECK(nice_ceiling(6.8) == 10.0);
}

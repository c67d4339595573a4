// The .cameramodel export: libmrcal and mrcal's Python load it, and its projections are
// OpenCV's projections with the same coefficients (cv::projectPoints) to 1e-6 px.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io/cameramodel_io.h"
#include "validate/mrcal_api.h"

using namespace decal;

namespace {

Calibration wide_calibration(double skew = 0) {
  Calibration c;
  c.camera.image_width = 1280;
  c.camera.image_height = 800;
  c.method = "zhang";
  c.camera.K = cv::Matx33d(558.4780870585967, skew, 620.4585053962692, 0, 560.5067667343917, 381.9394122875291, 0, 0, 1);
  c.opencv8 = {-0.2731, 0.0812, 0.00043, -0.00021, -0.0104, 0.0325, -0.0121, 0.00377};
  c.opencv_fit_rms_px = 0.0123;
  c.opencv_fit_max_px = 0.0456;
  c.rms = 0.26;
  return c;
}

std::vector<cv::Point3d> rays() {
  std::vector<cv::Point3d> X;
  for (double x = -1.0; x <= 1.0; x += 0.25)
    for (double y = -0.6; y <= 0.6; y += 0.2) X.emplace_back(x, y, 1.0);
  return X;
}

std::vector<cv::Point2d> opencv_projection(const Calibration& c, const std::vector<cv::Point3d>& X) {
  std::vector<cv::Point2d> q;
  cv::Matx33d K = c.camera.K;
  K(0, 1) = 0;  // what the file can hold
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, c.opencv8, q);
  return q;
}

}  // namespace

TEST_CASE("cameramodel export is read by libmrcal and projects like OpenCV", "[validate]") {
  const Calibration c = wide_calibration();
  const std::string text = format_cameramodel_opencv8(c);
  CHECK(text.find("# K has no skew") != std::string::npos);
  CHECK(text.find("RMS 0.0123") != std::string::npos);
  CHECK(text.find("max 0.0456") != std::string::npos);
  mrcal_cameramodel_t* m = mrcal_read_cameramodel_string(text.c_str(), static_cast<int>(text.size()));
  REQUIRE(m);
  CHECK(m->imagersize[0] == 1280);
  CHECK(m->imagersize[1] == 800);
  CHECK(m->intrinsics[0] == c.camera.K(0, 0));  // %.17g round-trips exactly
  CHECK(m->intrinsics[11] == c.opencv8[7]);
  for (int i = 0; i < 6; ++i) CHECK(m->rt_cam_ref[i] == 0);
  const auto X = rays();
  const auto q = opencv_projection(c, X);
  for (size_t i = 0; i < X.size(); ++i) {
    const mrcal_point3_t p = {{X[i].x, X[i].y, X[i].z}};
    mrcal_point2_t qm;
    REQUIRE(mrcal_project(&qm, nullptr, nullptr, &p, 1, &m->lensmodel, m->intrinsics));
    CHECK(std::hypot(qm.x - q[i].x, qm.y - q[i].y) < 1e-6);
  }
  mrcal_free_cameramodel(&m);
}

TEST_CASE("cameramodel export says what skew it drops", "[validate]") {
  const Calibration c = wide_calibration(0.8);
  const std::string text = format_cameramodel_opencv8(c);
  CHECK(text.find("# K has skew 0.80000000000000004 px") != std::string::npos);
  // |skew| * max(cy, H-1-cy) / fy
  CHECK(dropped_skew_max_px(c) == Approx(0.8 * (799 - 381.9394122875291) / 560.5067667343917));
  Calibration bad = c;
  bad.opencv8.resize(5);
  CHECK_THROWS(format_cameramodel_opencv8(bad));
}

TEST_CASE("cameramodel export loads in mrcal's Python with matching projections", "[validate]") {
  if (::access("/usr/bin/python3", X_OK) != 0) {
    WARN("no /usr/bin/python3: skipped");
    return;
  }
  const Calibration c = wide_calibration();
  char path[] = "/tmp/decal-cameramodel-test-XXXXXX";
  const int fd = ::mkstemp(path);
  REQUIRE(fd >= 0);
  ::close(fd);
  const std::string model = std::string(path) + ".cameramodel";
  std::rename(path, model.c_str());
  write_cameramodel_opencv8(model, c);
  const auto X = rays();
  std::ostringstream pts;
  pts.precision(17);
  for (const auto& x : X) pts << x.x << "," << x.y << "," << x.z << ";";
  const std::string out = model + ".out";
  const std::string cmd =
      "/usr/bin/python3 -c \"import sys, numpy as np, mrcal\n"
      "m = mrcal.cameramodel(sys.argv[1])\n"
      "v = np.array([[float(t) for t in p.split(',')] for p in sys.argv[2].split(';') if p])\n"
      "q = mrcal.project(v, *m.intrinsics())\n"
      "print(m.intrinsics()[0], *m.imagersize())\n"
      "[print('%.17g %.17g' % tuple(r)) for r in q]\" " +
      model + " '" + pts.str() + "' > " + out + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::string name;
  int w = 0, h = 0;
  in >> name >> w >> h;
  INFO("python said: " << name);
  REQUIRE(rc == 0);
  CHECK(name == "LENSMODEL_OPENCV8");
  CHECK(w == 1280);
  CHECK(h == 800);
  const auto q = opencv_projection(c, X);
  for (size_t i = 0; i < X.size(); ++i) {
    double u = NAN, v = NAN;
    in >> u >> v;
    CHECK(std::hypot(u - q[i].x, v - q[i].y) < 1e-6);
  }
  std::remove(model.c_str());
  std::remove(out.c_str());
}

TEST_CASE("a .cameramodel text libmrcal could crash on is refused before it is parsed", "[cameramodel]") {
  // each of these made mrcal_read_cameramodel_string read past the text or overflow the stack
  const std::string many_hashes(40, '#');
  const std::string pinhole = "{'lensmodel': 'LENSMODEL_PINHOLE', 'intrinsics': [1, 1, 1, 1], "
                              "'extrinsics': [0, 0, 0, 0, 0, 0], 'imagersize': [10, 10]}";
  const std::pair<std::string, std::string> bad[] = {
      {many_hashes, "m:1: the last comment has no end of line"},
      {"#\n{\n#", "m:3: the last comment has no end of line"},
      {pinhole + " # trailing", "m:1: the last comment has no end of line"},
      {"{'abc", "m:1: unterminated key string"},
      {"{'abc': 'def", "m:1: unterminated value string"},
      {"{'abc': [1, 2,", "m:1: unterminated list"},
      {"{'lensmodel': 'LENSMODEL_PINHOLE', 'intrinsics': [" + std::string(20000000, '1') + "]}",
       "m:1: a number of more than 40 characters"},
      {"{'lensmodel': '" + std::string(20000000, 'L') + "'}", "m:1: lensmodel name longer than 200 characters"},
      {std::string("{'a': 1}\0", 9), "m:1: contains a NUL byte"},
      {"# only a comment\n", "m:2: no '{'"},
      {pinhole + "\nmore", "m:2: text after the closing '}'"},
  };
  for (const auto& [text, message] : bad) CHECK_THROWS_WITH(check_cameramodel_text(text, "m"), Catch::StartsWith(message));
  CHECK_NOTHROW(check_cameramodel_text(pinhole + "\n# comment\n", "m"));
  CHECK_NOTHROW(check_cameramodel_text("# c\n{ 'lensmodel': \"L\", 'x': b'QUJD', 'y': -1.5e-3, 'z': ((1, 2), [3]), }\n", "m"));
}

TEST_CASE("every truncation of decal's export is refused or read by libmrcal, never a crash", "[cameramodel]") {
  const std::string text = format_cameramodel_opencv8(wide_calibration());
  CHECK_NOTHROW(check_cameramodel_text(text, "full"));
  int refused = 0, read = 0;
  for (size_t n = 0; n <= text.size(); ++n) {
    const std::string prefix = text.substr(0, n);
    try {
      check_cameramodel_text(prefix, "prefix");
    } catch (const decal::InputError&) {
      ++refused;
      continue;
    }
    mrcal_cameramodel_t* m = mrcal_read_cameramodel_string(prefix.c_str(), static_cast<int>(prefix.size()));
    if (m) ++read;
    mrcal_free_cameramodel(&m);
  }
  // only the whole text and the one without its last newline pass, and libmrcal reads both
  CHECK(read == 2);
  CHECK(refused == static_cast<int>(text.size()) - 1);
}

TEST_CASE("cameramodel export: OPENCV8 with the reason when the splined fit has no sample", "[validate]") {
  Calibration c = wide_calibration();
  c.opencv_fit_max_px = 1.5;  // > 2 x RMS 0.26: the rule asks for the spline
  REQUIRE(splined_export_reason(c).kind == SplinedReason::Kind::OpenCVError);
  char path[] = "/tmp/decal-cameramodel-fallback-XXXXXX";
  const int fd = ::mkstemp(path);
  REQUIRE(fd >= 0);
  ::close(fd);
  write_cameramodel(path, c, Observations{});  // no corners: no observed region to fit
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(path);
  std::string first, second;
  std::getline(text, first);
  std::getline(text, second);
  CHECK(first.rfind("# generated by decal", 0) == 0);
  CHECK(second.rfind("# not LENSMODEL_SPLINED_STEREOGRAPHIC although the LENSMODEL_OPENCV8 fit's max error 1.5 px", 0) == 0);
  CHECK(second.find("no usable sample") != std::string::npos);
  CHECK(text.str().find("'lensmodel':  'LENSMODEL_OPENCV8'") != std::string::npos);
}

// Calibration YAML: OpenCV's loaders get camera_matrix 3x3 and distortion_coefficients 1x8
// back, decal's reader rebuilds the whole Calibration exactly, two writes differ only in
// calibration_time, and malformed files name the file and the key.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"

using namespace decal;

namespace {

Calibration sample_calibration() {
  Calibration c;
  c.camera.image_width = 640;
  c.camera.image_height = 480;
  c.board_width = 9;
  c.board_height = 6;
  c.square_size = 0.025;
  c.length_unit = "m";
  c.method = "decoupled";
  c.calibration_time = "2026-12-13 12:00:00 +0000";
  c.camera.K = cv::Matx33d(535.91573396163199, 0.204494, 342.28315473308373, 0, 536.1 / 3.0 * 3.0, 235.57082909788173, 0, 0, 1);
  auto m = make_distortion_model("poly-r2-r4", {-1.0 / 3.0e6, 2.5e-13}, DistortionModel::Domain::Pixel,
                                 {320.25, 241.0 / 3.0});
  c.camera.distortion = std::shared_ptr<DistortionModel>(m.release());
  c.opencv8 = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964, -0.00028122100441115472,
               0.23839153080878486, 1e-17, -0.0, 1.0 / 7.0};
  c.opencv_fit_rms_px = 0.0123;
  c.opencv_fit_max_px = 0.0456;
  c.image_names = {"left01.jpg", "001.png", "dir/with:colon.png"};
  for (int i = 0; i < 3; ++i) {
    c.poses.push_back({cv::Vec3d(0.1 * i + 1.0 / 3.0, -0.2, 0.3 + i), cv::Vec3d(-0.07, 0.1 * i, 0.4 + i / 7.0)});
    c.per_view_rms.push_back(0.19296546 + i / 3.0);
  }
  c.per_view_outliers = {0, 2, 1};
  c.rms = 0.39259098975581364;
  c.test_rms = 0.41;
  c.test_rms_all = 0.53;
  c.test_outliers = 3;
  c.cross_validation = Calibration::CrossValidation{0.125, 0.5, 0.4375};
  c.correction = CorrectionStats{"projective", 123.5, 400, 37, 12.25, 0.0625, 17};
  return c;
}

std::string tmp_path(const std::string& leaf) {
  return "/tmp/decal_yaml_test_" + std::to_string(::getpid()) + "_" + leaf;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

// Text without the line starting with `key:` (single-line keys only).
std::string without_key(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string out, l;
  while (std::getline(in, l))
    if (l.rfind(key + ":", 0) != 0) out += l + "\n";
  return out;
}

std::string replace_line(const std::string& text, const std::string& key, const std::string& line) {
  std::istringstream in(text);
  std::string out, l;
  while (std::getline(in, l)) out += (l.rfind(key + ":", 0) == 0 ? line : l) + "\n";
  return out;
}

std::string read_error(const std::string& text) {
  const std::string path = tmp_path("bad.yaml");
  spit(path, text);
  std::string msg = "(no error)";
  try {
    read_calibration_yaml(path);
  } catch (const InputError& e) {
    msg = e.what();
  }
  std::remove(path.c_str());
  return msg;
}

}  // namespace

TEST_CASE("OpenCV's FileStorage reads camera_matrix 3x3 and distortion_coefficients 1x8", "[yaml]") {
  const Calibration c = sample_calibration();
  const std::string path = tmp_path("cv.yaml");
  write_calibration_yaml(path, c);
  CHECK(slurp(path).rfind("%YAML:1.0\n---\n", 0) == 0);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  REQUIRE(fs.isOpened());
  cv::Mat K, D, E, X;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  fs["per_view_reprojection_errors"] >> E;
  fs["extrinsic_parameters"] >> X;
  REQUIRE(K.rows == 3);
  REQUIRE(K.cols == 3);
  REQUIRE(D.rows == 1);
  REQUIRE(D.cols == 8);
  CHECK(K.type() == CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) CHECK(K.at<double>(r, k) == c.camera.K(r, k));
  for (int i = 0; i < 8; ++i) CHECK(D.at<double>(i) == c.opencv8[i]);
  REQUIRE(E.rows == 3);
  REQUIRE(E.cols == 1);
  REQUIRE(X.rows == 3);
  REQUIRE(X.cols == 6);
  CHECK(X.at<double>(2, 0) == c.poses[2].rvec[0]);
  CHECK(X.at<double>(2, 5) == c.poses[2].tvec[2]);
  CHECK(static_cast<int>(fs["nr_of_frames"]) == 3);
  CHECK(static_cast<int>(fs["nframes"]) == 3);
  CHECK(static_cast<int>(fs["image_width"]) == 640);
  CHECK(static_cast<int>(fs["board_height"]) == 6);
  CHECK(fs["square_size"].isReal());
  CHECK(static_cast<double>(fs["square_size"]) == 0.025);  // a double, not 2.5000000372529030e-02
  CHECK(static_cast<double>(fs["avg_reprojection_error"]) == c.rms);
  CHECK(static_cast<std::string>(fs["decal_version"]) == DECAL_VERSION);
  CHECK(static_cast<std::string>(fs["distortion_model"]) == "poly-r2-r4");
  CHECK(static_cast<std::string>(fs["distortion_domain"]) == "pixel");
  CHECK(static_cast<double>(fs["correction"]["cai_radius_px"]) == 123.5);
  cv::Mat P;
  fs["distortion_params"] >> P;
  CHECK(P.rows == 1);
  CHECK(P.cols == 2);
  fs.release();
  std::remove(path.c_str());
}

TEST_CASE("the YAML reader rebuilds the calibration exactly", "[yaml]") {
  const Calibration c = sample_calibration();
  const std::string path = tmp_path("rt.yaml");
  write_calibration_yaml(path, c);
  const Calibration r = read_calibration_yaml(path);
  std::remove(path.c_str());
  CHECK(r.camera.image_width == 640);
  CHECK(r.camera.image_height == 480);
  CHECK(r.board_width == 9);
  CHECK(r.board_height == 6);
  CHECK(r.square_size == c.square_size);
  CHECK(r.length_unit == "m");
  CHECK(r.method == "decoupled");
  CHECK(r.calibration_time == c.calibration_time);
  for (int i = 0; i < 9; ++i) CHECK(r.camera.K.val[i] == c.camera.K.val[i]);
  CHECK(r.opencv8 == c.opencv8);
  CHECK(r.opencv_fit_rms_px == c.opencv_fit_rms_px);
  CHECK(r.opencv_fit_max_px == c.opencv_fit_max_px);
  CHECK(r.image_names == c.image_names);
  REQUIRE(r.poses.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(r.poses[i].rvec == c.poses[i].rvec);
    CHECK(r.poses[i].tvec == c.poses[i].tvec);
  }
  CHECK(r.per_view_rms == c.per_view_rms);
  CHECK(r.per_view_outliers == c.per_view_outliers);
  CHECK(r.rms == c.rms);
  REQUIRE(r.test_rms);
  CHECK(*r.test_rms == 0.41);
  CHECK(r.test_rms_all == 0.53);
  CHECK(r.test_outliers == 3);
  REQUIRE(r.cross_validation);
  CHECK(r.cross_validation->halves_diff_rms_px == 0.125);
  CHECK(r.cross_validation->halves_diff_max_px == 0.5);
  CHECK(r.cross_validation->heldout_rms_px == 0.4375);
  REQUIRE(r.correction);
  CHECK(r.correction->kind == "projective");
  CHECK(r.correction->cai_radius_px == 123.5);
  CHECK(r.correction->cai_points == 400);
  CHECK(r.correction->moved_points == 37);
  CHECK(r.correction->objective_before == 12.25);
  CHECK(r.correction->objective_after == 0.0625);
  CHECK(r.correction->iterations == 17);
  REQUIRE(r.camera.distortion);
  CHECK(r.camera.distortion->name() == "poly-r2-r4");
  CHECK(r.camera.distortion->params() == c.camera.distortion->params());
  CHECK(r.camera.distortion->domain() == DistortionModel::Domain::Pixel);
  CHECK(r.camera.distortion->centre() == c.camera.distortion->centre());
  // the rebuilt camera projects exactly as the original
  const cv::Point3d X(0.3, -0.2, 1.1);
  CHECK(r.project(X)->x == c.project(X)->x);
  CHECK(r.project(X)->y == c.project(X)->y);
}

TEST_CASE("optional keys are written only when they apply", "[yaml]") {
  Calibration c = sample_calibration();
  c.test_rms.reset();
  c.test_rms_all.reset();
  c.test_outliers.reset();
  c.cross_validation.reset();
  c.per_view_outliers.clear();
  c.correction.reset();
  c.camera.distortion.reset();
  const std::string text = format_calibration_yaml(c);
  CHECK(text.find("test_reprojection_error") == std::string::npos);
  CHECK(text.find("test_outliers") == std::string::npos);
  CHECK(text.find("cross_validation") == std::string::npos);
  CHECK(text.find("per_view_outliers") == std::string::npos);
  CHECK(text.find("correction") == std::string::npos);
  CHECK(text.find("distortion_params") == std::string::npos);
  CHECK(text.find("distortion_model: none") != std::string::npos);
  const std::string path = tmp_path("opt.yaml");
  spit(path, text);
  const Calibration r = read_calibration_yaml(path);
  std::remove(path.c_str());
  CHECK_FALSE(r.camera.distortion);
  CHECK_FALSE(r.test_rms);
  CHECK_FALSE(r.cross_validation);
  CHECK_FALSE(r.correction);
  CHECK(r.per_view_outliers.empty());
}

TEST_CASE("two writes differ only in calibration_time", "[yaml]") {
  Calibration c = sample_calibration();
  CHECK(format_calibration_yaml(c) == format_calibration_yaml(c));
  c.calibration_time.clear();  // stamped with the current time by the writer
  const std::string a = format_calibration_yaml(c);
  c.calibration_time = "another time";
  const std::string b = format_calibration_yaml(c);
  CHECK(a != b);
  CHECK(without_key(a, "calibration_time") == without_key(b, "calibration_time"));
  CHECK(a.find("calibration_time: \"") != std::string::npos);
}

TEST_CASE("every registered model survives the YAML round trip", "[yaml]") {
  const auto names = distortion_model_names();
  REQUIRE_FALSE(names.empty());
  for (const auto& name : names) {
    INFO("model " << name);
    for (auto domain : {DistortionModel::Domain::Normalized, DistortionModel::Domain::Pixel}) {
      Calibration c = sample_calibration();
      const cv::Point2d centre = domain == DistortionModel::Domain::Pixel ? cv::Point2d(317.5, 239.25) : cv::Point2d(0, 0);
      c.camera.distortion = std::shared_ptr<DistortionModel>(make_distortion_model(name, {}, domain, centre).release());
      const std::string path = tmp_path("models.yaml");
      write_calibration_yaml(path, c);
      const Calibration r = read_calibration_yaml(path);
      std::remove(path.c_str());
      REQUIRE(r.camera.distortion);
      CHECK(r.camera.distortion->name() == name);
      CHECK(r.camera.distortion->params() == c.camera.distortion->params());
      CHECK(r.camera.distortion->domain() == domain);
      if (c.camera.distortion->has_centre()) CHECK(r.camera.distortion->centre() == centre);
    }
  }
}

TEST_CASE("malformed calibration files name the file and the key", "[yaml]") {
  const std::string good = format_calibration_yaml(sample_calibration());
  const std::string path = tmp_path("bad.yaml");
  struct Case {
    const char* what;
    std::string text;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"not YAML", "%YAML:1.0\n---\ncamera_matrix: [ : \n", "not a readable YAML/XML calibration file"},
      {"no camera_matrix", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n", "missing key camera_matrix"},
      {"no image_width", "%YAML:1.0\n---\nimage_height: 480\n", "missing key image_width"},
      {"image_width a string", replace_line(good, "image_width", "image_width: wide"), "key image_width: is not a number"},
      {"image_width fractional", replace_line(good, "image_width", "image_width: 640.5"), "key image_width: is not an integer"},
      {"decal file without method", without_key(good, "method"), "missing key method"},
      {"decal file without length_unit", without_key(good, "length_unit"), "missing key length_unit"},
      {"decal file without distortion_model", without_key(good, "distortion_model"), "missing key distortion_model"},
      {"decal file without distortion_domain", without_key(good, "distortion_domain"), "missing key distortion_domain"},
      {"decal file without opencv_fit_rms_px", without_key(good, "opencv_fit_rms_px"), "missing key opencv_fit_rms_px"},
      {"decal file without nr_of_frames", without_key(good, "nr_of_frames"), "missing key nr_of_frames"},
      {"frame counts disagree", replace_line(good, "nframes", "nframes: 4"), "key nframes: differs from nr_of_frames"},
      {"more frames than rows", replace_line(replace_line(good, "nframes", "nframes: 4"), "nr_of_frames", "nr_of_frames: 4"),
       "key per_view_reprojection_errors: is 3x1, expected 4x1"},
      {"unknown model", replace_line(good, "distortion_model", "distortion_model: fancy"), "unknown distortion model 'fancy'"},
      {"bad domain", replace_line(good, "distortion_domain", "distortion_domain: sideways"), "unknown distortion domain"},
      {"unknown unit", replace_line(good, "length_unit", "length_unit: furlong"), "key length_unit: unknown length unit"},
      {"camera_matrix not a matrix", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: 3\n",
       "key camera_matrix: is not an !!opencv-matrix"},
      {"camera_matrix 2x3",
       "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 3\n"
       "   dt: d\n   data: [ 1., 0., 0., 0., 1., 0. ]\n",
       "key camera_matrix: is 2x3, expected 3x3"},
      {"camera_matrix last row wrong",
       "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
       "   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 2. ]\n",
       "key camera_matrix: is not [fx skew cx; 0 fy cy; 0 0 1]"},
      {"six distortion coefficients",
       "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
       "   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n"
       "   rows: 1\n   cols: 6\n   dt: d\n   data: [ 0., 0., 0., 0., 0., 0. ]\n",
       "key distortion_coefficients: has 6 elements"},
      // cv::read would allocate 3 x 333333333 doubles (8 GB) before finding the data short (fuzzer)
      {"camera_matrix larger than its data",
       "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
       "   cols: 333333333\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n",
       "key camera_matrix: declares 3x333333333 but holds 9 numbers"},
  };
  for (const Case& c : cases) {
    INFO("case: " << c.what);
    const std::string msg = read_error(c.text);
    INFO("message: " << msg);
    CHECK(msg.rfind(tmp_path("bad.yaml") + ": ", 0) == 0);
    CHECK(msg.find(c.message) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
  CHECK_THROWS_WITH(read_calibration_yaml("/nonexistent/cal.yaml"),
                    Catch::StartsWith("/nonexistent/cal.yaml: cannot open calibration file"));
}

TEST_CASE("a plain OpenCV calibration file is read with its coefficients", "[yaml]") {
  const std::string path = std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left/original/left_intrinsics.yml";
  const Calibration r = read_calibration_yaml(path);
  CHECK(r.camera.image_width == 640);
  CHECK(r.camera.image_height == 480);
  CHECK(r.board_width == 9);
  CHECK(r.camera.K(0, 0) == 5.3591573396163199e+02);
  CHECK(r.camera.K(1, 1) == 5.3591573396163199e+02);
  CHECK(r.camera.K(0, 2) == 3.4228315473308373e+02);
  CHECK(r.camera.K(1, 2) == 2.3557082909788173e+02);
  // 5x1 (k1 k2 p1 p2 k3) padded to OpenCV's 8
  CHECK(r.opencv8 == std::vector<double>{-2.6637260909660682e-01, -3.8588898922304653e-02, 1.7831947042852964e-03,
                                         -2.8122100441115472e-04, 2.3839153080878486e-01, 0, 0, 0});
  CHECK(r.rms == 3.9259098975581364e-01);
  REQUIRE(r.per_view_rms.size() == 13);
  CHECK(r.per_view_rms[1] == Approx(1.18204820).epsilon(1e-7));  // stored as float
  REQUIRE(r.poses.size() == 13);
  CHECK(r.poses[0].rvec[0] == 1.6866673097722978e-01);
  CHECK(r.poses[0].tvec[2] == 3.9970206949907272e-01);
  CHECK(r.image_names.empty());
  bool have_opencv8 = false;
  for (const auto& n : distortion_model_names()) have_opencv8 |= n == "opencv8";
  if (have_opencv8) {
    REQUIRE(r.camera.distortion);
    CHECK(r.camera.distortion->name() == "opencv8");
    CHECK(r.camera.distortion->params() == r.opencv8);
  } else {
    CHECK_FALSE(r.camera.distortion);
  }
}

TEST_CASE("writing is atomic and reports the path", "[yaml]") {
  const Calibration c = sample_calibration();
  CHECK_THROWS_WITH(write_calibration_yaml("/nonexistent-dir/cal.yaml", c), Catch::StartsWith("/nonexistent-dir/cal.yaml: cannot write"));
  const std::string path = tmp_path("over.yaml");
  spit(path, "old content");
  write_calibration_yaml(path, c);
  CHECK(slurp(path) == format_calibration_yaml(c));
  std::remove(path.c_str());
  Calibration bad = c;
  bad.per_view_rms.pop_back();
  CHECK_THROWS_AS(format_calibration_yaml(bad), InputError);
}

TEST_CASE("a calibration without views or distortion model round trips", "[yaml]") {
  Calibration c;  // empty matrices and sequences must read back (MatIterator on 0xN divides by 0)
  c.camera.image_width = 320;
  c.camera.image_height = 200;
  c.method = "zhang";
  c.camera.K = cv::Matx33d(300, 0, 160, 0, 300, 100, 0, 0, 1);
  const std::string path = tmp_path("empty.yaml");
  write_calibration_yaml(path, c);
  const Calibration r = read_calibration_yaml(path);
  std::remove(path.c_str());
  CHECK(r.poses.empty());
  CHECK(r.per_view_rms.empty());
  CHECK(r.image_names.empty());
  CHECK_FALSE(r.camera.distortion);
  CHECK(r.camera.K(0, 2) == 160);
  CHECK(r.opencv8 == std::vector<double>(8, 0.0));
}

TEST_CASE("random mutations of a YAML file read or raise InputError naming the file", "[yaml]") {
  const std::string good = format_calibration_yaml(sample_calibration());
  const std::string alphabet = "0123456789.-e:[]{}!, \n#\"'abcxyz";
  std::mt19937 rng(7);
  const auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  const std::string path = tmp_path("fuzz.yaml");
  int read_ok = 0, rejected = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string t = good;
    for (int e = 0, n = 1 + static_cast<int>(pick(3)); e < n; ++e) {
      const size_t at = pick(t.size());
      switch (pick(3)) {
        case 0: t.erase(at, 1 + pick(8)); break;
        case 1: t.insert(at, 1, alphabet[pick(alphabet.size())]); break;
        default: t[at] = alphabet[pick(alphabet.size())];
      }
    }
    spit(path, t);
    try {
      read_calibration_yaml(path);
      ++read_ok;
    } catch (const InputError& e) {
      ++rejected;
      INFO("text:\n" << t << "\nmessage: " << e.what());
      CHECK(std::string(e.what()).rfind(path + ":", 0) == 0);  // "PATH: ..." or "PATH:LINE: ..." 
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
  }
  std::remove(path.c_str());
  CHECK(read_ok > 20);
  CHECK(rejected > 20);
}

TEST_CASE("a YAML whose top level is not a map is bad input, not an OpenCV assertion", "[yaml]") {
  for (const std::string text : {"%YAML:1.0\n- 1\n- 2\n", "%YAML:1.0\n- image_width: 640\n"})
    CHECK_THROWS_WITH(parse_calibration_yaml(text, "list.yaml"), "list.yaml: not a YAML/XML map of keys");
}

TEST_CASE("a key that OpenCV's parser fails on with std::length_error is bad input", "[yaml]") {
  std::string text = format_calibration_yaml(sample_calibration());
  text.replace(text.find("   data:"), 8, "   :adat");  // found by fuzz/calibration_yaml_fuzz.cc
  CHECK_THROWS_WITH(parse_calibration_yaml(text, "cut.yaml"), Catch::StartsWith("cut.yaml: not a readable YAML/XML"));
}

TEST_CASE("a text with NUL bytes is refused before cv::FileStorage (its XML parser crashed)", "[yaml]") {
  std::ifstream in(DECAL_SOURCE_DIR "/fuzz/corpus/calibration_yaml/regress-xml-nul-segv.xml", std::ios::binary);
  std::stringstream found;  // by fuzz/calibration_yaml_fuzz.cc
  found << in.rdbuf();
  REQUIRE(found.str().size() > 100);
  CHECK_THROWS_WITH(parse_calibration_yaml(found.str(), "nul.xml"), "nul.xml: contains a NUL byte: not a text file");
}

TEST_CASE("a foreign file's length_unit is checked like decal's own (it is written back)", "[yaml]") {
  const std::string text = "%YAML:1.0\nimage_width: 640\nimage_height: 480\nlength_unit: Mm\n"
                           "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                           "   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n";
  CHECK_THROWS_WITH(parse_calibration_yaml(text, "unit.yaml"), Catch::StartsWith("unit.yaml: key length_unit:"));
  std::string mm = text;
  mm.replace(mm.find("Mm"), 2, "mm");
  CHECK(parse_calibration_yaml(mm, "unit.yaml").length_unit == "mm");
}

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/io/corners_io.h"
#include "core/imaging/detect.h"
#include "core/error.h"

using namespace decal;

namespace {

const std::string kSamples = "/work/shared/data/opencv-samples-left";

std::string samples_dir() {
  const std::string local = std::string(DECAL_SOURCE_DIR) + "/samples/opencv-left";
  if (std::filesystem::exists(local + "/corners.vnl") && std::filesystem::exists(local + "/original/left01.jpg"))
    return local;
  return kSamples;
}
std::string image_path(const std::string& dir, const std::string& name) {
  return dir + "/original/" + name;
}

// Anti-aliased image of a chessboard with W x H inner corners seen through the homography
// H (board units -> pixels; corner (r,c) at board point (c, r)). Square (i,j), i in 0..H,
// j in 0..W, covers x in [j-1, j], y in [i-1, i] and is black when i+j is even, so the
// square between corners 0, 1, W, W+1 is black. One white square of border, then grey.
cv::Mat render_board(const cv::Matx33d& H, int W, int Hn, cv::Size size) {
  const cv::Matx33d Hi = H.inv();
  cv::Mat img(size, CV_8UC1);
  constexpr int kSub = 4;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      double acc = 0;
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const cv::Vec3d p = Hi * cv::Vec3d(x - 0.5 + (sx + 0.5) / kSub, y - 0.5 + (sy + 0.5) / kSub, 1.0);
          const double bx = p[0] / p[2], by = p[1] / p[2];
          double v = 128;
          if (bx > -2 && bx < W + 1 && by > -2 && by < Hn + 1) {
            v = 235;
            if (bx > -1 && bx < W && by > -1 && by < Hn) {
              const int j = static_cast<int>(std::floor(bx)) + 1, i = static_cast<int>(std::floor(by)) + 1;
              if ((i + j) % 2 == 0) v = 20;
            }
          }
          acc += v;
        }
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(acc / (kSub * kSub));
    }
  return img;
}

// Camera with f = 500 px looking at the board centre; roll `roll_deg` about the optical axis,
// a small tilt so that the view is not fronto-parallel.
cv::Matx33d board_homography(int W, int Hn, double roll_deg, cv::Size size) {
  const double roll = roll_deg * CV_PI / 180.0;
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0.25, -0.15, 0.0), R);
  const cv::Matx33d Rz(std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll), 0, 0, 0, 1);
  R = Rz * R;
  const double Z = (std::max(W, Hn) + 3) * 500.0 / (0.6 * std::min(size.width, size.height));
  const cv::Matx33d K(500, 0, (size.width - 1) / 2.0, 0, 500, (size.height - 1) / 2.0, 0, 0, 1);
  // board point (X, Y) -> centred board point -> camera
  const cv::Matx33d centre(1, 0, -(W - 1) / 2.0, 0, 1, -(Hn - 1) / 2.0, 0, 0, 1);
  const cv::Matx33d Rt(R(0, 0), R(0, 1), 0, R(1, 0), R(1, 1), 0, R(2, 0), R(2, 1), Z);
  return K * Rt * centre;
}

std::vector<cv::Point2d> true_corners(const cv::Matx33d& H, int W, int Hn) {
  std::vector<cv::Point2d> q;
  for (int r = 0; r < Hn; ++r)
    for (int c = 0; c < W; ++c) {
      const cv::Vec3d p = H * cv::Vec3d(c, r, 1);
      q.emplace_back(p[0] / p[2], p[1] / p[2]);
    }
  return q;
}

double max_diff(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, cv::norm(a[i] - b[i]));
  return m;
}

// Index of the relabelling g of `truth` that `got` is (max difference < tol), or -1.
int which_relabelling(const std::vector<cv::Point2d>& got, const std::vector<cv::Point2d>& truth, int W, int Hn,
                      double tol, double* err) {
  const auto maps = grid_relabellings(W, Hn);
  for (size_t g = 0; g < maps.size(); ++g) {
    std::vector<cv::Point2d> t(truth.size());
    for (size_t i = 0; i < t.size(); ++i) t[i] = truth[maps[g][i]];
    *err = max_diff(got, t);
    if (*err < tol) return static_cast<int>(g);
  }
  return -1;
}

double row_direction_cos(const std::vector<cv::Point2d>& q, int W, int Hn) {
  cv::Point2d u(0, 0);
  for (int r = 0; r < Hn; ++r) u += q[r * W + W - 1] - q[r * W];
  return u.x / cv::norm(u);
}

}  // namespace

TEST_CASE("grid relabellings are the rectangle and square symmetries", "[detect]") {
  const auto r = grid_relabellings(3, 2);
  REQUIRE(r.size() == 4);
  CHECK(r[0] == std::vector<int>{0, 1, 2, 3, 4, 5});
  CHECK(r[1] == std::vector<int>{5, 4, 3, 2, 1, 0});
  const auto s = grid_relabellings(3, 3);
  REQUIRE(s.size() == 8);
  for (const auto& m : s) {  // each a permutation, all distinct
    std::vector<int> sorted = m;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 9; ++i) CHECK(sorted[i] == i);
  }
  for (size_t a = 0; a < s.size(); ++a)
    for (size_t b = a + 1; b < s.size(); ++b) CHECK(s[a] != s[b]);
}

TEST_CASE("detect on the OpenCV samples: same order, same corners, better calibration", "[detect]") {
  const std::string dir = samples_dir();
  CornersReadOptions ro;
  ro.warn_skipped = false;
  const Observations ref = read_corners_vnl(dir + "/corners.vnl", 9, 6, ro);
  REQUIRE(ref.views.size() == 13);
  const Board board = make_uniform_board(9, 6, 25.0, "mm");
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> ours, theirs;
  std::vector<double> diffs;
  for (const View& v : ref.views) {
    const std::string base = std::filesystem::path(v.name).filename().string();
    const cv::Mat gray = cv::imread(image_path(dir, base), cv::IMREAD_GRAYSCALE);
    REQUIRE(!gray.empty());
    const auto q = detect_chessboard(gray, board);
    REQUIRE(q.has_value());
    std::vector<double> d;
    for (size_t i = 0; i < q->size(); ++i) d.push_back(cv::norm((*q)[i] - v.points[i]));
    std::sort(d.begin(), d.end());
    INFO(base << " median " << d[d.size() / 2] << " max " << d.back());
    // Same index order as the sample file (OpenCV's own, which puts a black square first):
    // a different labelling would be off by a whole square (> 20 px) almost everywhere.
    CHECK(d[d.size() / 2] < 0.1);
    diffs.insert(diffs.end(), d.begin(), d.end());
    object.emplace_back(board.points.begin(), board.points.end());
    ours.emplace_back(q->begin(), q->end());
    theirs.emplace_back(v.points.begin(), v.points.end());
  }
  std::sort(diffs.begin(), diffs.end());
  const double median = diffs[diffs.size() / 2], p95 = diffs[diffs.size() * 95 / 100];
  CHECK(median < 0.05);
  CHECK(p95 < 1.0);
  // The sample file used cornerSubPix's fixed 11 px half window, which drags some edge
  // corners of small boards by up to 6 px; the same OpenCV calibration (flags of
  // left_intrinsics.yml) fits ours much better.
  auto rms_of = [&](const std::vector<std::vector<cv::Point2f>>& img) {
    cv::Mat K, D;
    std::vector<cv::Mat> rv, tv;
    return cv::calibrateCamera(object, img, cv::Size(640, 480), K, D, rv, tv, cv::CALIB_FIX_ASPECT_RATIO);
  };
  const double rms_ours = rms_of(ours), rms_theirs = rms_of(theirs);
  CHECK(rms_theirs == Approx(0.4088).margin(0.002));
  CHECK(rms_ours < 0.2);
  WARN("vs sample corners.vnl: median " << median << " px, 95% " << p95 << " px, max " << diffs.back()
       << " px; calibrateCamera RMS ours " << rms_ours << " px, sample's " << rms_theirs << " px");
}

TEST_CASE("orient_grid undoes every re-labelling of the sample detections", "[detect]") {
  const std::string dir = samples_dir();
  CornersReadOptions ro;
  ro.warn_skipped = false;
  const Observations ref = read_corners_vnl(dir + "/corners.vnl", 9, 6, ro);
  const Board board = make_uniform_board(9, 6, 25.0, "mm");
  for (const View& v : ref.views) {
    const std::string base = std::filesystem::path(v.name).filename().string();
    const cv::Mat gray = cv::imread(image_path(dir, base), cv::IMREAD_GRAYSCALE);
    REQUIRE(!gray.empty());
    for (const auto& map : grid_relabellings(9, 6)) {
      std::vector<cv::Point2d> shuffled(v.points.size());
      for (size_t i = 0; i < map.size(); ++i) shuffled[i] = v.points[map[i]];
      INFO(base);
      CHECK(max_diff(orient_grid(shuffled, board, gray), v.points) == 0.0);
    }
  }
}

TEST_CASE("detect on rendered boards: accuracy and the orientation rule at any roll", "[detect]") {
  const cv::Size size(640, 480);
  for (const auto& [W, Hn] : {std::make_pair(9, 6), std::make_pair(8, 6), std::make_pair(7, 7), std::make_pair(6, 6)}) {
    const Board board = make_uniform_board(W, Hn, 10.0, "mm");
    for (double roll : {0.0, 30.0, 80.0, 100.0, 170.0, -135.0}) {
      const cv::Matx33d H = board_homography(W, Hn, roll, size);
      const cv::Mat img = render_board(H, W, Hn, size);
      const auto q = detect_chessboard(img, board);
      INFO(W << "x" << Hn << " roll " << roll);
      REQUIRE(q.has_value());
      double err = 0;
      const int g = which_relabelling(*q, true_corners(H, W, Hn), W, Hn, 0.5, &err);
      REQUIRE(g >= 0);
      // Sub-pixel accuracy on a 4x4-supersampled render with ~30 px squares: measured max
      // 0.07..0.13 px, 0.25 px when the edges are nearly aligned with the pixel grid.
      CHECK(err < 0.35);
      const double cos_u = row_direction_cos(*q, W, Hn);
      if (W != Hn && (W + Hn) % 2 == 1) {
        CHECK(g == 0);  // W+H odd: the black first square fixes the labelling at any roll
      } else if (W != Hn) {
        CHECK((g == 0 || g == 1));  // W+H even: 180 degrees by the row direction, no mirror
        CHECK(cos_u > 0);
      } else if (W % 2 == 1) {
        CHECK((g == 0 || g == 1));  // colour fixes 90-degree turns; 180 by the row direction
        CHECK(cos_u > 0);
      } else {
        CHECK((g == 0 || g == 1 || g == 6 || g == 7));  // rotations only, never a mirror
        CHECK(cos_u > std::cos(CV_PI / 4) - 1e-9);
      }
    }
  }
}

TEST_CASE("detect returns nothing on an image without a board", "[detect]") {
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  cv::randu(blank, 100, 160);
  CHECK_FALSE(detect_chessboard(blank, make_uniform_board(9, 6, 25.0, "mm")).has_value());
}

TEST_CASE("detect_images names an unreadable image", "[detect]") {
  const std::string bad = std::string(DECAL_SOURCE_DIR) + "/CMakeLists.txt";
  try {
    detect_images({bad}, make_uniform_board(9, 6, 25.0, "mm"), true);
    FAIL("no exception");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("CMakeLists.txt") != std::string::npos);
  }
}

#include "core/imaging/detect.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/imaging/charuco.h"
#include "core/imaging/image_io.h"

namespace decal {

namespace {

// Longest image side searched at full resolution; larger images are searched reduced.
constexpr int kMaxSearchSide = 2000;

double cross(const cv::Point2d& a, const cv::Point2d& b) { return a.x * b.y - a.y * b.x; }

// Mean row direction (column index increasing) and mean column direction.
std::pair<cv::Point2d, cv::Point2d> grid_axes(const std::vector<cv::Point2d>& q, int w, int h) {
  cv::Point2d u(0, 0), v(0, 0);
  for (int r = 0; r < h; ++r) u += q[r * w + w - 1] - q[r * w];
  for (int c = 0; c < w; ++c) v += q[(h - 1) * w + c] - q[c];
  return {u * (1.0 / h), v * (1.0 / w)};
}

// Mean intensity of a small patch at the centre of inner square (r,c).
std::optional<double> square_intensity(const std::vector<cv::Point2d>& q, int w, int r, int c,
                                       const cv::Mat& gray) {
  const cv::Point2d a = q[r * w + c], b = q[r * w + c + 1], d = q[(r + 1) * w + c], e = q[(r + 1) * w + c + 1];
  const cv::Point2d m = (a + b + d + e) * 0.25;
  const double side = std::min(cv::norm(b - a), cv::norm(d - a));
  const int half = std::max(1, static_cast<int>(std::lround(0.2 * side)));
  const int x0 = std::max(0, static_cast<int>(std::lround(m.x)) - half);
  const int y0 = std::max(0, static_cast<int>(std::lround(m.y)) - half);
  const int x1 = std::min(gray.cols - 1, static_cast<int>(std::lround(m.x)) + half);
  const int y1 = std::min(gray.rows - 1, static_cast<int>(std::lround(m.y)) + half);
  if (x1 < x0 || y1 < y0) return std::nullopt;
  return cv::mean(gray(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1)))[0];
}

// True when the squares of even (r+c) parity are darker than the odd ones.
bool even_squares_darker(const std::vector<cv::Point2d>& q, int w, int h, const cv::Mat& gray) {
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (int r = 0; r + 1 < h; ++r)
    for (int c = 0; c + 1 < w; ++c)
      if (auto i = square_intensity(q, w, r, c, gray)) {
        sum[(r + c) % 2] += *i;
        ++n[(r + c) % 2];
      }
  if (n[0] == 0 || n[1] == 0) return false;
  return sum[0] / n[0] < sum[1] / n[1];
}

double smallest_spacing(const std::vector<cv::Point2d>& q, int w, int h) {
  double d = 1e300;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      if (c + 1 < w) d = std::min(d, cv::norm(q[r * w + c + 1] - q[r * w + c]));
      if (r + 1 < h) d = std::min(d, cv::norm(q[(r + 1) * w + c] - q[r * w + c]));
    }
  return d;
}

// cornerSubPix half window: 0.3 x the smallest corner spacing, 2..11 px. Larger windows
// reach past the board's narrow white margin on small boards: on OpenCV's left02.jpg the
// fixed 11 of OpenCV's sample moves three edge corners by 5 px (calibration RMS of the 13
// sample views 0.41 px with 11, 0.18 px with this rule).
int subpix_half_window(double spacing) {
  return std::clamp(static_cast<int>(std::lround(0.3 * spacing)), 2, 11);
}

std::vector<cv::Point2d> to_double(const std::vector<cv::Point2f>& p) {
  return std::vector<cv::Point2d>(p.begin(), p.end());
}

}  // namespace

std::vector<std::vector<int>> grid_relabellings(int w, int h) {
  // new (r,c) -> old (r',c'): the symmetries of the rectangle (of the square when w == h).
  using Map = std::pair<int, int> (*)(int, int, int, int);
  std::vector<Map> maps = {
      [](int r, int c, int, int) { return std::make_pair(r, c); },
      [](int r, int c, int W, int H) { return std::make_pair(H - 1 - r, W - 1 - c); },
      [](int r, int c, int W, int) { return std::make_pair(r, W - 1 - c); },
      [](int r, int c, int, int H) { return std::make_pair(H - 1 - r, c); },
  };
  if (w == h) {
    maps.push_back([](int r, int c, int, int) { return std::make_pair(c, r); });
    maps.push_back([](int r, int c, int W, int) { return std::make_pair(W - 1 - c, W - 1 - r); });
    maps.push_back([](int r, int c, int W, int) { return std::make_pair(c, W - 1 - r); });
    maps.push_back([](int r, int c, int W, int) { return std::make_pair(W - 1 - c, r); });
  }
  std::vector<std::vector<int>> out;
  for (Map m : maps) {
    std::vector<int> idx(static_cast<size_t>(w) * h);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const auto [ro, co] = m(r, c, w, h);
        idx[r * w + c] = ro * w + co;
      }
    out.push_back(std::move(idx));
  }
  return out;
}

std::vector<cv::Point2d> orient_grid(const std::vector<cv::Point2d>& points, const Board& board,
                                     const cv::Mat& gray) {
  const int w = board.width, h = board.height;
  if (static_cast<int>(points.size()) != w * h)
    throw InputError("orient_grid: " + std::to_string(points.size()) + " points for a " + std::to_string(w) +
                     "x" + std::to_string(h) + " board");
  const cv::Point3d& P0 = board.points[0];
  const cv::Point3d X = board.points[w - 1] - P0, Y = board.points[(h - 1) * w] - P0;
  const bool board_right_handed = X.x * Y.y - X.y * Y.x > 0;

  struct Candidate {
    std::vector<cv::Point2d> q;
    bool dark_first;
    double cos_u;  // cosine between the mean row direction and the image +x axis
  };
  std::vector<Candidate> kept;
  for (const auto& idx : grid_relabellings(w, h)) {
    std::vector<cv::Point2d> q(points.size());
    for (size_t i = 0; i < idx.size(); ++i) q[i] = points[idx[i]];
    const auto [u, v] = grid_axes(q, w, h);
    if ((cross(u, v) > 0) != board_right_handed) continue;  // 1. handedness
    const double nu = cv::norm(u);
    const bool dark = even_squares_darker(q, w, h, gray);
    kept.push_back({std::move(q), dark, nu > 0 ? u.x / nu : -1});
  }
  if (kept.empty()) return points;  // degenerate grid (collinear): nothing to decide
  // 2. colour: keep the dark-first labellings when the colours separate the candidates.
  const bool any_dark = std::any_of(kept.begin(), kept.end(), [](const Candidate& c) { return c.dark_first; });
  const bool any_light = std::any_of(kept.begin(), kept.end(), [](const Candidate& c) { return !c.dark_first; });
  // 3. geometry: the row direction closest to the image's +x axis.
  const Candidate* best = nullptr;
  for (const auto& c : kept) {
    if (any_dark && any_light && !c.dark_first) continue;
    if (!best || c.cos_u > best->cos_u + 1e-12) best = &c;
  }
  return best->q;
}

std::optional<std::vector<cv::Point2d>> detect_chessboard(const cv::Mat& gray_in, const Board& board) {
  CV_Assert(gray_in.type() == CV_8UC1);
  const cv::Size pattern(board.width, board.height);
  const int side = std::max(gray_in.cols, gray_in.rows);
  const double scale = side > kMaxSearchSide ? static_cast<double>(kMaxSearchSide) / side : 1.0;
  cv::Mat search = gray_in;
  if (scale < 1.0) cv::resize(gray_in, search, cv::Size(), scale, scale, cv::INTER_AREA);
  // Pixel-centre convention: q_full = (q_small + 0.5) / scale - 0.5.
  auto to_full = [scale](std::vector<cv::Point2f>& p) {
    if (scale < 1.0)
      for (auto& q : p) q = cv::Point2f(static_cast<float>((q.x + 0.5) / scale - 0.5),
                                        static_cast<float>((q.y + 0.5) / scale - 0.5));
  };

  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (cv::findChessboardCorners(search, pattern, corners, flags) &&
      static_cast<int>(corners.size()) == board.size()) {
    to_full(corners);
    const double spacing = smallest_spacing(to_double(corners), board.width, board.height);
    const int half = subpix_half_window(spacing);
    cv::cornerSubPix(gray_in, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
  } else {
    corners.clear();
    if (!cv::findChessboardCornersSB(search, pattern, corners,
                                     cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY) ||
        static_cast<int>(corners.size()) != board.size())
      return std::nullopt;
    to_full(corners);
    if (scale < 1.0) {
      const double spacing = smallest_spacing(to_double(corners), board.width, board.height);
      const int half = subpix_half_window(spacing);
      cv::cornerSubPix(gray_in, corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
    }
  }
  return orient_grid(to_double(corners), board, gray_in);
}

Observations detect_images(const std::vector<std::string>& paths, const Board& board, bool quiet,
                           std::vector<cv::Size>* sizes, DistinctFiles* distinct) {
  DistinctFiles own("image");
  DistinctFiles& seen = distinct ? *distinct : own;
  for (const std::string& path : paths) seen.add(path);
  Observations obs;
  obs.width = board.width;
  obs.height = board.height;
  for (const std::string& path : paths) {
    unsigned long long hash = 0;
    const cv::Mat gray = read_image_gray(path, quiet, &hash);
    seen.add_content(path, hash);
    if (sizes) sizes->push_back(gray.size());
    if (board.charuco) {  // partial views kept, their missing corners at weight 0
      View v = detect_charuco(gray, board);
      if (charuco_view_usable(v, board)) {
        v.name = path;
        obs.views.push_back(std::move(v));
      } else {
        if (!quiet)
          std::cerr << "decal: warning: " << path << ": " << v.count_present() << " ChArUco corners found (at least "
                    << kMinCharucoCorners << " over 2 rows and 2 columns needed), skipped\n";
        obs.skipped.push_back(path);
      }
      continue;
    }
    if (auto q = detect_chessboard(gray, board)) {
      View v;
      v.name = path;
      v.points = std::move(*q);
      v.weights.assign(v.points.size(), 1.0);
      obs.views.push_back(std::move(v));
    } else {
      if (!quiet)
        std::cerr << "decal: warning: " << path << ": no " << board.width << "x" << board.height
                  << " chessboard found\n";
      obs.skipped.push_back(path);
    }
  }
  return obs;
}

}  // namespace decal

#include "core/imaging/charuco.h"

#include <algorithm>
#include <utility>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace decal {

namespace {

const std::vector<std::pair<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>>& dictionaries() {
  using namespace cv::aruco;
  static const std::vector<std::pair<std::string, PREDEFINED_DICTIONARY_NAME>> all = {
      {"DICT_4X4_50", DICT_4X4_50},       {"DICT_4X4_100", DICT_4X4_100},
      {"DICT_4X4_250", DICT_4X4_250},     {"DICT_4X4_1000", DICT_4X4_1000},
      {"DICT_5X5_50", DICT_5X5_50},       {"DICT_5X5_100", DICT_5X5_100},
      {"DICT_5X5_250", DICT_5X5_250},     {"DICT_5X5_1000", DICT_5X5_1000},
      {"DICT_6X6_50", DICT_6X6_50},       {"DICT_6X6_100", DICT_6X6_100},
      {"DICT_6X6_250", DICT_6X6_250},     {"DICT_6X6_1000", DICT_6X6_1000},
      {"DICT_7X7_50", DICT_7X7_50},       {"DICT_7X7_100", DICT_7X7_100},
      {"DICT_7X7_250", DICT_7X7_250},     {"DICT_7X7_1000", DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", DICT_APRILTAG_16h5}, {"DICT_APRILTAG_25h9", DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", DICT_APRILTAG_36h10}, {"DICT_APRILTAG_36h11", DICT_APRILTAG_36h11}};
  return all;
}

const CharucoLayout& layout(const Board& board) {
  if (!board.charuco) throw InputError("internal: a ChArUco detection on a board without a ChArUco layout");
  return *board.charuco;
}

cv::Ptr<cv::aruco::Dictionary> dictionary(const std::string& name) {
  for (const auto& [n, id] : dictionaries())
    if (n == name) return cv::aruco::getPredefinedDictionary(id);
  std::string known;
  for (const auto& [n, id] : dictionaries()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--dictionary: unknown '" + name + "' (OpenCV's: " + known + ")");
}

// OpenCV's board in units of the square (only the marker-to-square ratio matters here).
cv::Ptr<cv::aruco::CharucoBoard> opencv_board(const Board& board) {
  const CharucoLayout& l = layout(board);
  return cv::aruco::CharucoBoard::create(l.squares_x, l.squares_y, 1.0f, static_cast<float>(l.marker / board.spacing),
                                         dictionary(l.dictionary));
}

// Smallest distance from corner i to its present row/column neighbours; 0 when it has none.
double neighbour_spacing(const View& view, const Board& board, int i) {
  const int r = i / board.width, c = i % board.width;
  double d = 0;
  const int dr[] = {0, 0, 1, -1}, dc[] = {1, -1, 0, 0};
  for (int k = 0; k < 4; ++k) {
    const int rr = r + dr[k], cc = c + dc[k];
    if (rr < 0 || rr >= board.height || cc < 0 || cc >= board.width || !view.present(rr * board.width + cc)) continue;
    const double n = cv::norm(view.points[rr * board.width + cc] - view.points[i]);
    d = d == 0 ? n : std::min(d, n);
  }
  return d;
}

// OpenCV 4.6's own refinement in interpolateCornersCharuco lands about (+0.5, +0.5) px off
// (measured on rendered views: mean error 0.48 px along each axis, max 0.9 px), so every
// corner is refined again by cornerSubPix. Its half window stays inside the white gap between
// the corner and the markers' black borders, (square - marker) / 2 on each side: 0.6 x that
// gap in pixels, 2..11 px (wider windows reach the markers: 0.4 px errors at 1.1 x the gap).
// A corner that the refinement moves farther than its window is dropped.
void refine_corners(const cv::Mat& gray, const Board& board, View& view) {
  const double gap_ratio = (board.spacing - board.charuco->marker) / 2 / board.spacing;
  const View start = view;
  for (int i = 0; i < board.size(); ++i) {
    if (!start.present(i)) continue;
    const double spacing = neighbour_spacing(start, board, i);
    if (!(spacing > 0)) {  // an isolated corner: nothing tells its window
      view.weights[i] = 0.0;
      continue;
    }
    const int half = std::clamp(static_cast<int>(0.6 * gap_ratio * spacing), 2, 11);
    std::vector<cv::Point2f> p = {cv::Point2f(static_cast<float>(start.points[i].x), static_cast<float>(start.points[i].y))};
    cv::cornerSubPix(gray, p, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 1e-4));
    const cv::Point2d q(p[0].x, p[0].y);
    if (cv::norm(q - start.points[i]) > half) view.weights[i] = 0.0;
    else view.points[i] = q;
  }
}

}  // namespace

std::vector<std::string> aruco_dictionary_names() {
  std::vector<std::string> out;
  for (const auto& [n, id] : dictionaries()) out.push_back(n);
  return out;
}

void check_charuco_board(const Board& board) {
  const CharucoLayout& l = layout(board);
  const int markers = l.squares_x * l.squares_y / 2;  // one per white square
  const int available = dictionary(l.dictionary)->bytesList.rows;
  if (markers > available)
    throw InputError("--dictionary: a " + std::to_string(l.squares_x) + "x" + std::to_string(l.squares_y) +
                     " ChArUco board has " + std::to_string(markers) + " markers, " + l.dictionary + " only " +
                     std::to_string(available));
}

View detect_charuco(const cv::Mat& gray, const Board& board) {
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Ptr<cv::aruco::CharucoBoard> cv_board = opencv_board(board);
  View view;
  view.points.assign(board.size(), cv::Point2d(0, 0));
  view.weights.assign(board.size(), 0.0);

  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  std::vector<int> marker_ids;
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(gray, cv_board->dictionary, marker_corners, marker_ids, params, rejected);
  if (marker_ids.empty()) return view;
  // Markers missed at first, recovered where the layout predicts them from the found ones.
  cv::aruco::refineDetectedMarkers(gray, cv_board, marker_corners, marker_ids, rejected);

  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, cv_board, corners, ids);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0 || ids[k] >= board.size()) continue;
    view.points[ids[k]] = cv::Point2d(corners[k].x, corners[k].y);
    view.weights[ids[k]] = 1.0;
  }
  refine_corners(gray, board, view);
  return view;
}

bool charuco_view_usable(const View& view, const Board& board) {
  std::vector<bool> row(board.height, false), col(board.width, false);
  int n = 0;
  for (int i = 0; i < board.size(); ++i)
    if (view.present(i)) {
      ++n;
      row[i / board.width] = true;
      col[i % board.width] = true;
    }
  int rows = 0, cols = 0;
  for (bool r : row) rows += r;
  for (bool c : col) cols += c;
  return n >= kMinCharucoCorners && rows >= 2 && cols >= 2;
}

}  // namespace decal

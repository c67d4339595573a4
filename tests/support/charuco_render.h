// Synthetic views of a ChArUco board through a known camera, for the ChArUco tests: the board
// is drawn by cv::aruco::CharucoBoard::draw and seen by an OpenCV camera (K, distortion
// coefficients, pose), rendered with 3x3 supersampling. The true corner of board index i
// (OpenCV's ChArUco id i) is cv::projectPoints of (col + 1, row + 1) squares in OpenCV's board
// frame; decal's Board has the same corners shifted by one square.
#pragma once
#include <vector>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/board.h"

namespace decal::testing {

struct CharucoCamera {
  cv::Size size{800, 600};
  cv::Matx33d K{520, 0, 404, 0, 520, 297, 0, 0, 1};
  std::vector<double> dist{-0.28, 0.08, 0, 0, 0};  // OpenCV's k1 k2 p1 p2 k3
};

struct CharucoPose {
  cv::Vec3d rvec, tvec;  // camera_from_board, OpenCV's board frame (units of `board.unit`)
};

class CharucoRenderer {
 public:
  CharucoRenderer(const Board& board, const CharucoCamera& camera) : board_(board), cam_(camera) {
    const CharucoLayout& l = *board.charuco;
    auto dict = cv::aruco::getPredefinedDictionary(dictionary_id(l.dictionary));
    auto b = cv::aruco::CharucoBoard::create(l.squares_x, l.squares_y, 1.0f,
                                             static_cast<float>(l.marker / board.spacing), dict);
    // One white square of margin around the board.
    b->draw(cv::Size((l.squares_x + 2) * kTexelsPerSquare, (l.squares_y + 2) * kTexelsPerSquare), texture_,
            kTexelsPerSquare, 1);
    // Normalised ray of every supersampled pixel, shared by the views: undistortPoints on the
    // pixel grid (one border pixel), then bilinear interpolation to the sub-pixels.
    const int W = cam_.size.width + 2, H = cam_.size.height + 2;
    std::vector<cv::Point2f> px;
    px.reserve(static_cast<size_t>(W) * H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) px.emplace_back(static_cast<float>(x - 1), static_cast<float>(y - 1));
    std::vector<cv::Point2f> rays;
    cv::undistortPoints(px, rays, cam_.K, cam_.dist, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
    cv::Mat grid(H, W, CV_32FC2, rays.data());
    cv::Mat mx(cam_.size * kSub, CV_32FC1), my(cam_.size * kSub, CV_32FC1);
    for (int y = 0; y < mx.rows; ++y)
      for (int x = 0; x < mx.cols; ++x) {
        mx.at<float>(y, x) = static_cast<float>((x + 0.5) / kSub - 0.5 + 1);
        my.at<float>(y, x) = static_cast<float>((y + 0.5) / kSub - 0.5 + 1);
      }
    cv::remap(grid, rays_, mx, my, cv::INTER_LINEAR);
  }

  // 8-bit grayscale view; the background beyond the board's margin is mid-grey.
  cv::Mat render(const CharucoPose& pose) const {
    cv::Matx33d R;
    cv::Rodrigues(pose.rvec, R);
    const cv::Matx33d M(R(0, 0), R(0, 1), pose.tvec[0], R(1, 0), R(1, 1), pose.tvec[1], R(2, 0), R(2, 1), pose.tvec[2]);
    const double k = kTexelsPerSquare / board_.spacing, m = kTexelsPerSquare - 0.5;  // board -> texel centres
    // texel ~ T (ray x, y, 1); the third coordinate is the board point's 1/depth along the ray
    const cv::Matx33d T = cv::Matx33d(k, 0, m, 0, k, m, 0, 0, 1) * M.inv();
    cv::Mat tx(rays_.size(), CV_32FC1), ty(rays_.size(), CV_32FC1);
    for (int y = 0; y < rays_.rows; ++y)
      for (int x = 0; x < rays_.cols; ++x) {
        const cv::Vec2f r = rays_.at<cv::Vec2f>(y, x);
        const cv::Vec3d t = T * cv::Vec3d(r[0], r[1], 1.0);
        const bool in_front = t[2] > 0;  // the ray meets the board's plane ahead of the camera
        tx.at<float>(y, x) = in_front ? static_cast<float>(t[0] / t[2]) : -1e6f;
        ty.at<float>(y, x) = in_front ? static_cast<float>(t[1] / t[2]) : -1e6f;
      }
    cv::Mat fine, out;
    cv::remap(texture_, fine, tx, ty, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
    cv::resize(fine, out, cam_.size, 0, 0, cv::INTER_AREA);
    return out;
  }

  // True pixel of every board corner (board order); `inside` says which lie in the image.
  std::vector<cv::Point2d> corners(const CharucoPose& pose, std::vector<bool>* inside = nullptr) const {
    std::vector<cv::Point3d> obj;
    for (int r = 0; r < board_.height; ++r)
      for (int c = 0; c < board_.width; ++c) obj.emplace_back((c + 1) * board_.spacing, (r + 1) * board_.spacing, 0);
    std::vector<cv::Point2d> q;
    cv::projectPoints(obj, pose.rvec, pose.tvec, cam_.K, cam_.dist, q);
    if (inside) {
      inside->clear();
      for (const auto& p : q)
        inside->push_back(p.x >= 0 && p.y >= 0 && p.x <= cam_.size.width - 1 && p.y <= cam_.size.height - 1);
    }
    return q;
  }

 private:
  static constexpr int kTexelsPerSquare = 96;
  static constexpr int kSub = 3;

  static cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary_id(const std::string& name) {
    using namespace cv::aruco;
    if (name == "DICT_5X5_100") return DICT_5X5_100;
    if (name == "DICT_6X6_250") return DICT_6X6_250;
    return DICT_4X4_50;
  }

  Board board_;
  CharucoCamera cam_;
  cv::Mat texture_;
  cv::Mat rays_;  // CV_32FC2: normalised ray (x, y) of every supersampled pixel
};

// A calibration set: views around the image, tilted up to ~35 degrees, three of them reaching
// out of the frame. Board of `board.spacing`-sided squares, about 0.25..0.45 m away (mm boards).
inline std::vector<CharucoPose> charuco_poses(const Board& board) {
  const double w = (board.width + 2) * board.spacing, h = (board.height + 2) * board.spacing;
  std::vector<CharucoPose> poses;
  // (tilt about x, tilt about y, roll) in degrees, centre offset in board widths, distance factor
  struct P { double ax, ay, az, ox, oy, d; };
  const P table[] = {
      {0, 0, 0, 0, 0, 1.3},        {25, 0, 5, 0, 0, 1.3},       {-25, 10, -5, 0, 0, 1.3},
      {0, 30, 0, 0, 0, 1.3},       {10, -30, 10, 0, 0, 1.3},    {-15, -15, 0, -0.35, -0.3, 1.1},
      {15, 15, 0, 0.35, 0.3, 1.1}, {20, -20, -10, 0.35, -0.3, 1.1}, {-20, 20, 0, -0.35, 0.3, 1.1},
      {0, 20, 0, 0.75, 0, 1.0},    {20, 0, 0, 0, 0.65, 1.0},    {-10, -25, 0, -0.7, -0.45, 1.0},
  };
  for (const P& p : table) {
    const double d2r = CV_PI / 180.0;
    cv::Matx33d Rx, Ry, Rz;
    cv::Rodrigues(cv::Vec3d(p.ax * d2r, 0, 0), Rx);
    cv::Rodrigues(cv::Vec3d(0, p.ay * d2r, 0), Ry);
    cv::Rodrigues(cv::Vec3d(0, 0, p.az * d2r), Rz);
    const cv::Matx33d R = Rz * Ry * Rx;
    // The board's centre at (ox * w, oy * w) off the axis, at distance d * w (fills ~ the width).
    const cv::Vec3d centre(w / 2, h / 2, 0);
    const cv::Vec3d at(p.ox * w, p.oy * w, p.d * w);
    CharucoPose pose;
    cv::Rodrigues(R, pose.rvec);
    pose.tvec = at - R * centre;
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace decal::testing

// The calibration board: W x H object points on the plane Z = 0, in row-major board
// order (index = row * width + col), and the families of straight lines through them
// that the projective constraints use.
//
// Conventions used everywhere in decal:
//   - pixel (0,0) is the centre of the top-left pixel (OpenCV's and mrcal's convention);
//   - transforms are named target_from_source (cam_from_board maps board -> camera);
//   - lengths are in the board's unit (Board::unit), which the outputs keep.
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace decal {

// A ChArUco board (OpenCV's aruco): squares_x x squares_y squares, an ArUco marker of
// `dictionary` in every white square. Its corners are the (squares_x-1) x (squares_y-1) inner
// ones; corner i of the board is OpenCV's ChArUco corner id i (row-major from the corner
// next to the black top-left square).
struct CharucoLayout {
  int squares_x = 0, squares_y = 0;
  double marker = 0.0;     // marker side, in the board's unit
  std::string dictionary;  // OpenCV's name, e.g. DICT_4X4_50
};

struct Board {
  int width = 0;    // corners per row
  int height = 0;   // rows
  std::vector<cv::Point3d> points;  // width*height, Z = 0, row-major
  std::string unit = "mm";          // mm | cm | m | in
  double spacing = 0.0;             // nominal spacing in `unit` (0 when given by a points file)
  std::optional<CharucoLayout> charuco;  // set for ChArUco boards (spacing = the square's side)

  int size() const { return width * height; }
  int index(int row, int col) const { return row * width + col; }

  // Lines through the corners, each an ordered list of point indices (>= 3 points):
  std::vector<std::vector<int>> rows() const;          // constant row
  std::vector<std::vector<int>> columns() const;       // constant column
  std::vector<std::vector<int>> diagonals() const;     // row - col constant
  std::vector<std::vector<int>> antidiagonals() const; // row + col constant
};

// Equally spaced board: point (row, col) = (col * spacing, row * spacing, 0).
Board make_uniform_board(int width, int height, double spacing, const std::string& unit);

// ChArUco board of squares_x x squares_y squares (>= 3 each) of side `square`, markers of side
// `marker` (0 < marker < square): a uniform board of the inner corners with the layout set.
// The dictionary name is not checked here (core/imaging/charuco.h does). Throws InputError.
Board make_charuco_board(int squares_x, int squares_y, double square, double marker, const std::string& unit,
                         const std::string& dictionary);

// Conversion factor from `unit` to metres (mm, cm, m, in). Throws InputError on others.
double metres_per_unit(const std::string& unit);

}  // namespace decal

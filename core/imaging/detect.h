// Chessboard corner detection for "decal detect": OpenCV's detector, sub-pixel refined,
// re-labelled into the board's row-major order with one orientation rule for every view.
//
// Detection: cv::findChessboardCorners (ADAPTIVE_THRESH | NORMALIZE_IMAGE | FAST_CHECK) +
// cv::cornerSubPix (half window 0.3 x the smallest corner spacing, at most OpenCV's
// samples/cpp/calibration.cpp's fixed 11); when that finds nothing, cv::findChessboardCornersSB
// (EXHAUSTIVE | ACCURACY, refined by itself). Images larger than 2000 px are searched at a
// reduced scale and refined at full resolution.
//
// Orientation rule (orient_grid). A detector returns the W x H grid in one of the grid's
// symmetric re-labellings: for W != H the identity, the 180-degree rotation and the two
// mirrors; for W == H also the 90-degree rotations and the transposes. decal picks one by:
//   1. Handedness. With the board's own axes  x = P(0,W-1) - P(0,0),  y = P(H-1,0) - P(0,0)
//      (object coordinates) and the image's  u = mean over rows of q(r,W-1) - q(r,0),
//      v = mean over columns of q(H-1,c) - q(0,c), sign(u x v) must equal sign(x x y):
//      the camera sees the board's front (board z = x X y points away from the camera, pose
//      with positive det). This removes the mirrors and transposes.
//   2. Colour. Inner square (r,c) lies between corners (r,c),(r,c+1),(r+1,c),(r+1,c+1);
//      squares of equal (r+c) parity have one colour. Keep the labellings in which the
//      even-parity squares are the darker ones (square (0,0), next to the first corner, is
//      black) -- OpenCV 4.6's own classic detector already labels so. This separates the
//      180-degree rotation when W + H is odd, and the 90-degree ones when W == H is odd.
//   3. Geometry, for what colour cannot separate (180 degrees when W + H is even, and on
//      square boards): the labelling whose mean row direction u makes the smallest angle
//      with the image's +x axis (first corner top-left in the board's own rotated frame).
//      Consistent across views as long as the board's roll stays within +-90 degrees
//      (+-45 on even square boards) -- the unavoidable limit of an unmarked board.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/distinct_inputs.h"
#include "core/observations.h"

namespace decal {

// The W*H corners of `board` in an 8-bit grayscale image, in board order (orient_grid), or
// nullopt when the board is not found.
std::optional<std::vector<cv::Point2d>> detect_chessboard(const cv::Mat& gray, const Board& board);

// Re-labels a detected grid (points in some symmetric labelling of the W x H grid) by the rule
// above. `gray` is the image the points came from (for the square colours).
std::vector<cv::Point2d> orient_grid(const std::vector<cv::Point2d>& points, const Board& board,
                                     const cv::Mat& gray);

// All symmetric re-labellings of a W x H grid: each maps new index -> old index. The first is
// the identity. 4 for W != H, 8 for W == H.
std::vector<std::vector<int>> grid_relabellings(int width, int height);

// Runs detect_chessboard (detect_charuco for a ChArUco board: views with fewer corners than
// charuco_view_usable asks are skipped) on each image file. Images where the board is not found go to
// Observations::skipped with a warning on stderr (unless `quiet`). An image that cannot be
// read fully (read_image_gray) throws InputError naming it; so does the same image twice
// (DistinctFiles: every path is checked before the first detection, the contents as they are
// read). View names are the paths as given. `sizes`, when given, receives each image's size,
// in the order of `paths`. `distinct`, when given, also holds the images of earlier calls
// (one rig's cameras); else a fresh one is used.
Observations detect_images(const std::vector<std::string>& paths, const Board& board, bool quiet = false,
                           std::vector<cv::Size>* sizes = nullptr, DistinctFiles* distinct = nullptr);

}  // namespace decal

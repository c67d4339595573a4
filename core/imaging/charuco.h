// ChArUco corner detection with OpenCV 4.6's aruco module: the markers are found and decoded
// (cv::aruco::detectMarkers, then refineDetectedMarkers with the board's layout), each inner
// corner is placed by the local homography of its two neighbouring markers
// (cv::aruco::interpolateCornersCharuco) and refined by cornerSubPix (charuco.cc: the window
// stays between the corner and the markers). A corner counts when both of its
// markers were decoded, so a board reaching out of the frame gives its visible corners and
// the others are missing (weight 0, written "- - -" in corners.vnl).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/observations.h"

namespace decal {

// OpenCV's predefined dictionaries, by name (DICT_4X4_50 ... DICT_7X7_1000, DICT_ARUCO_ORIGINAL,
// DICT_APRILTAG_16h5/25h9/36h10/36h11).
std::vector<std::string> aruco_dictionary_names();

// Throws InputError naming the flag when `board.charuco` names no predefined dictionary or the
// dictionary holds fewer markers than the board's white squares.
void check_charuco_board(const Board& board);

// The corners of a ChArUco `board` in an 8-bit grayscale image: a View (without name) of
// board.size() points, weight 1 where found and 0 where not.
View detect_charuco(const cv::Mat& gray, const Board& board);

// What decal's pipeline needs of one view: at least 8 corners over at least 2 rows and 2
// columns of the board (the decoupled method's per-view minimum).
constexpr int kMinCharucoCorners = 8;
bool charuco_view_usable(const View& view, const Board& board);

}  // namespace decal

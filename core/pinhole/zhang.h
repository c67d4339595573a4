// Zhang's closed-form pin-hole calibration from views of a plane (Z. Zhang, "A flexible
// new technique for camera calibration", IEEE PAMI 22(11), 2000, sections 2-3; MSR-TR-98-71).
//
// 1. Per view the homography H ~ K [r1 r2 t] from board (X, Y) to pixels (cv::findHomography,
//    least squares on all present corners with its normalisation and LM refinement).
// 2. The image of the absolute conic B = K^-T K^-1 (symmetric, b = (B11 B12 B22 B13 B23 B33))
//    from h1^T B h2 = 0 and h1^T B h1 = h2^T B h2 (Zhang eq. 8-9: v12^T b = 0,
//    (v11 - v22)^T b = 0) stacked over the views into V b = 0, b = the right singular vector
//    of the smallest singular value. Pixels are first mapped by a similarity T (centroid 0,
//    RMS radius sqrt 2) so that V is well conditioned; K = T^-1 K_T.
// 3. Intrinsics WITH skew from B (Zhang appendix B):
//    v0 = (B12 B13 - B11 B23)/(B11 B22 - B12^2), lambda = B33 - (B13^2 + v0 (B12 B13 - B11 B23))/B11,
//    alpha = sqrt(lambda/B11), beta = sqrt(lambda B11/(B11 B22 - B12^2)),
//    gamma = -B12 alpha^2 beta / lambda, u0 = gamma v0 / beta - B13 alpha^2 / lambda.
// 4. Extrinsics: r1 = s K^-1 h1, r2 = s K^-1 h2, r3 = r1 x r2, t = s K^-1 h3, s = 1/|K^-1 h1|
//    (sign chosen so that t_z > 0), R projected onto SO(3) by SVD (closest rotation in
//    Frobenius norm, Zhang appendix C).
//
// Degenerate input throws NumericalError naming the views: fewer than 3 views with distinct
// orientations (two views whose board planes are parallel have the same vanishing line
// l = h1 x h2 and give the same constraints; views parallel to the image plane, l = (0,0,1),
// count as one orientation), V with a null space of dimension > 1 (sigma_5 / sigma_1 below
// 1e-5), or B not positive definite.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/camera/model.h"
#include "core/observations.h"

namespace decal {

struct ZhangInit {
  cv::Matx33d K = cv::Matx33d::eye();        // [alpha gamma u0; 0 beta v0; 0 0 1]
  std::vector<Pose> poses;                    // cam_from_board per view
  std::vector<cv::Matx33d> homographies;      // pixel_from_board (X, Y, 1) per view
  double conditioning = 0;                    // sigma_5 / sigma_1 of the normalised V
};

// Homography pixel_from_board of one view (needs >= 4 present corners; else NumericalError).
cv::Matx33d board_homography(const Board& board, const View& view);

// Vanishing line of the board plane in the image (unit 3-vector, sign fixed so that the
// last non-zero component is positive), in the similarity-normalised pixel frame `T`.
cv::Vec3d vanishing_line(const cv::Matx33d& H, const cv::Matx33d& T);

// Steps 1-4 on the observations as they are (no distortion model). Used by the zhang
// pipeline on the detected corners and by the decoupled pipeline on corrected points.
ZhangInit zhang_closed_form(const Board& board, const Observations& obs);

// Pose of one view from its homography and K (step 4).
Pose pose_from_homography(const cv::Matx33d& K, const cv::Matx33d& H);

// Initial distortion parameters by linear least squares (Zhang section 3.3, eq. 13, with
// the model's own parameter Jacobian at zero distortion): with the ideal projections
// x_ij = pi(R_i P_j + t_i) and the detected q_ij,
//   K * distort(x; k) - q  ~  K * (x + D(x) k) - q  = 0
// solved for the parameters listed in `free` (indices into params(); the others stay 0).
// Exact for models linear in their parameters (poly-*, opencv8 with k4 = k5 = k6 = 0).
// The model must be Normalized-domain, differentiable, with its centre at 0.
std::vector<double> linear_distortion_guess(const Board& board, const Observations& obs, const ZhangInit& init,
                                            const DistortionModel& model, const std::vector<int>& free);

}  // namespace decal

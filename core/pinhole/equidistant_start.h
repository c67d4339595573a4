// A start for fisheye models from the equidistant law (r = f theta), in place of Zhang's pin-hole
// closed form: on the raw corners of a fisheye the closed form is
// biased and, as the field widens, ends in the wrong basin or fails (mrcal seeds its fisheye
// models from such a core, too).
//
// Principal point at the image centre, fx = fy = f. For each f on a grid (14 values) that puts the image's
// half-diagonal at 20 to 120 degrees off the axis, then by golden section (8-9 steps) on log f around the
// best: the corners are unprojected through the equidistant law (theta = |q - c| / f, corners
// past 85 degrees left out), each view's pose comes from PnP on those rays (IPPE, else OpenCV's
// iterative PnP), and the score is the truncated (20 px) squared pixel error of every present
// corner reprojected through the same law (the grid, then golden section on log f, cx, cy in
// turn; searched on at most 8 views spread over the set, whose choice then gives every view its
// pose, or searched again on all views when it does not). Then the model's parameters are fitted so that its law approximates the equidistant one
// over the angles the corners span (least squares on 32 angles up to the widest corner's, from
// the model's default parameters; kannala-brandt stays at k = 0, its law exactly), and from there
// `model` is refined loosely with K (skew fixed) and the poses on the corners the start puts within
// 80 degrees of the axis, so that the full refinement that follows starts with every corner inside
// the model's domain.
// Returns K and the poses (the homographies are left empty) and sets the model's parameters.
// NumericalError when no focal gives every view a pose.
#pragma once
#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/model.h"
#include "core/observations.h"
#include "core/pinhole/zhang.h"

namespace decal {

ZhangInit equidistant_start(const Board& board, const Observations& obs, cv::Size image_size, DistortionModel& model);

}  // namespace decal

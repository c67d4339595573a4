// The start of the rig's joint least squares from each camera's own calibration.
//
// For two cameras i, j seeing frame f (board poses cam_i_from_board_f, cam_j_from_board_f
// from their single-camera calibrations), the frame's relative pose is
//   cam_j_from_cam_i(f) = cam_j_from_board_f * inverse(cam_i_from_board_f).
// Over the shared frames the pair's pose is their robust average: the rotation is the
// chordal L1 mean (Weiszfeld's iteration on the 3x3 matrices, projected onto SO(3) by SVD;
// Hartley et al., "Rotation averaging", IJCV 2013, section 5.3), the translation the
// component-wise median. A pair's weight is its number of shared frames; the cameras are
// joined to the reference through the maximum spanning tree of that graph (Prim), each
// camera's cam_from_ref the product along its tree path, so a camera that shares no frame
// with the reference is placed through another one. Each frame's ref_from_board comes from
// the camera that sees most of its corners: inverse(cam_from_ref) * cam_from_board.
#pragma once
#include <vector>

#include "core/camera/calibration.h"
#include "core/rig/rig_frames.h"
#include "core/types.h"

namespace decal {

struct RigStart {
  std::vector<Pose> cam_from_ref;    // per camera (identity for the reference)
  std::vector<Pose> ref_from_board;  // per frame
  std::vector<int> parent;           // spanning tree: the camera each was placed from (-1: reference)
};

// Robust average of relative poses (header comment). Requires at least one pose.
Pose average_poses(const std::vector<Pose>& poses);

// Pose algebra (cam_from_board convention): a * b and inverse(a).
Pose compose(const Pose& a, const Pose& b);
Pose inverse(const Pose& a);

// Throws InputError naming the first camera that no chain of shared frames joins to the
// reference, and the frames it has (rig_start's check, before any calibration).
void check_rig_connected(const RigViews& rv, int reference);

// cals[c].poses follow rv.cameras[c].views. Throws InputError naming a camera that shares
// no frame with any camera joined to the reference, and the frames it has.
RigStart rig_start(const RigViews& rv, const std::vector<Calibration>& cals, int reference);

}  // namespace decal

// Held-out epipolar error of a rig: needs no board pose, so it judges the extrinsics and the
// intrinsics together on frames the calibration never saw.
//
// For cameras i < j both seeing corner k of frame f at pixels q_i, q_j: the unit rays
// u_i = unproject_i(q_i), u_j = unproject_j(q_j) in their cameras, (R, t) = cam_j_from_cam_i
// = E_j E_i^-1, and n = t x (R u_i) the normal of the epipolar plane of u_i in camera j. The
// corner's error is the angle between u_j and that plane times camera j's focal length,
//     e = fx_j * asin(|n . u_j| / |n|)     (px),
// and the figure is the RMS of e over every such corner (and pair of cameras).
#pragma once
#include <string>
#include <vector>

#include "core/rig/rig.h"
#include "core/rig/rig_frames.h"

namespace decal {

struct EpipolarError {
  double rms_px = 0;
  int corners = 0;
  std::vector<double> frame_rms_px;  // per frame of the test views (0 where none scored)
};

// `test` names cameras in rig order; its frames are its own. Corners that do not unproject
// are left out. NumericalError when no corner is seen by two cameras.
EpipolarError epipolar_error(const Rig& rig, const RigViews& test);

}  // namespace decal

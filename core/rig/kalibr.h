// A rig as a Kalibr camchain.yaml (the file kalibr_calibrate_cameras writes and Kalibr,
// basalt and OpenVINS read):
//
//   cam0:
//     camera_model: pinhole            # pinhole | ds | eucm  (core/rig/kalibr_fit.h)
//     intrinsics: [fu, fv, pu, pv]     # ds: [xi, alpha, fu, fv, pu, pv]; eucm: [alpha, beta, ...]
//     distortion_model: radtan         # radtan | equidistant | none
//     distortion_coeffs: [k1, k2, r1, r2]
//     resolution: [W, H]
//     rostopic: /cam0/image_raw
//   cam1:
//     T_cn_cnm1:                       # 4x4, cam0 coordinates -> cam1's, translation in metres
//     - [r00, r01, r02, tx]
//     ...
//
// Cameras in the rig's order; camN's T_cn_cnm1 = cam_from_ref_N cam_from_ref_{N-1}^-1 with its
// translation converted from the board's length unit to metres. Numbers with 17 significant
// digits (YAML 1.1 floats, as the ROS writer's).
//
// A camera whose model has no exact Kalibr equivalent is written as its best fit only when
// the fit's max error over the observed region is within options.max_fit_px, with a warning
// returned (for stderr) and a comment in the file giving the fit's RMS and max; beyond it the
// export is refused (InputError, exit 2) naming the camera and its fit, and nothing is written.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "core/observations.h"
#include "core/rig/kalibr_fit.h"
#include "core/rig/rig.h"

namespace decal {

struct KalibrExportOptions {
  double max_fit_px = 1.0;  // refuse a best fit whose max error exceeds this (px)
};

// The Kalibr models of the rig's cameras (kalibr_camera), `obs[i]` the corners of camera i.
std::vector<KalibrCamera> kalibr_cameras(const Rig& rig, const std::vector<Observations>& obs);

// The camchain text; `warnings` receives one line per fitted camera.
std::string format_kalibr_camchain(const Rig& rig, const std::vector<KalibrCamera>& cams,
                                   std::vector<std::string>* warnings = nullptr);

// Writes the rig's Kalibr camchain.yaml atomically at `path`; returns the warnings to print on stderr.
std::vector<std::string> write_kalibr_camchain(const std::string& path, const Rig& rig,
                                               const std::vector<Observations>& obs,
                                               const KalibrExportOptions& options = {});

}  // namespace decal

// What `decal validate` asks of libdecal_validate.so (validate/validate.h, dlopen-ed by
// tool/validate.cc so that no other command loads mrcal) and what it answers: the module's
// whole interface, so that the tool names no header of validate/.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"

namespace decal {

struct MrcalCheckRequest {
  std::string calib_path;
  std::vector<std::string> corners_paths;
  Board board;
  cv::Size image_size;
  std::optional<std::string> mrcal_model_path;  // else run mrcal-calibrate-cameras
  std::optional<std::string> lensmodel;         // for the run; default: the module's choice
  double tolerance_px = 0.5;
  std::optional<std::string> report_path;
  std::optional<std::string> plots_dir;
  bool mrcal_flat_board = false;       // run mrcal with --skip-calobject-warp-solve
  double mrcal_timeout_seconds = 600;  // --mrcal-timeout: bound on each run of mrcal's tools (0 = none)
};

struct MrcalCheckVerdict {
  bool pass = false;
  double observed_rms_px = 0;  // the verdict's figure: the observed-region difference's RMS
  std::string summary;         // the line decal validate prints
};

// The module's entry point, "decal_validate_entry". Throws InputError and NumericalError
// (both sides share libdecal_core and libstdc++); a failed verdict is !pass, not an exception.
using MrcalCheckEntry = void (*)(const MrcalCheckRequest*, MrcalCheckVerdict*);
constexpr const char* kMrcalCheckEntry = "decal_validate_entry";

// decal validate --rig: one mrcal-calibrate-cameras run with one glob per camera on the same
// corners, then each camera compared as above and each extrinsic relative to camera 0:
//   rotation   angle of R_decal R_mrcal^T (degrees)
//   translation |t_decal - t_mrcal| in the board's unit (mrcal given --object-spacing in it)
// where decal's cam_from_cam0 = cam_from_ref_i * (cam_from_ref_0)^-1 and mrcal's is rt_cam_ref
// (mrcal puts camera 0 at its reference).
struct MrcalRigCheckRequest {
  std::string rig_path;                  // RIG.yaml; camera i's own model in RIG-camI.yaml
  std::vector<std::string> corners_paths;
  std::vector<std::string> camera_globs;  // one per camera of the rig, in its order
  Board board;
  std::string lensmodel = "LENSMODEL_OPENCV8";
  double tolerance_px = 0.5;
  double max_rotation_deg = 0.1;
  double max_translation = 1;            // board unit
  bool mrcal_flat_board = false;
  double mrcal_timeout_seconds = 600;
};

struct MrcalRigCheckVerdict {
  bool pass = false;
  std::vector<std::string> lines;  // one per camera, then one per extrinsic
};

using MrcalRigCheckEntry = void (*)(const MrcalRigCheckRequest*, MrcalRigCheckVerdict*);
constexpr const char* kMrcalRigCheckEntry = "decal_validate_rig_entry";

}  // namespace decal

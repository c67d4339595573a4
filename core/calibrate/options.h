// What `decal calibrate` is asked to do, and the one place where that request is checked.
#pragma once
#include <optional>
#include <string>

namespace decal {

struct CalibrateOptions {
  std::string method = "decoupled";      // decoupled | zhang
  std::string correction = "projective"; // projective | paper (decoupled only)
  std::string model;                     // empty: the method's default model (core/camera/registry.h)
  bool refine = true;                    // decoupled: the final joint refinement
  double cai_deg = 25.0;                 // paper correction: central-area incidence
  std::optional<double> focal_px;        // known focal length, if given
  double focal_weight = 0.0;             // projective correction: J_FL regulariser weight (0 = off)
  bool reject_outliers = true;
  bool board_warp = false;               // refine the board's bow (core/board_warp.h) in the final LM
};

// Throws InputError, naming the flag, for an unknown method, correction or model, a model the
// method cannot use, a value out of range or a combination that cannot be honoured.
void validate_options(const CalibrateOptions& options);

// The model the options ask for: --model, else the method's default.
std::string chosen_model(const CalibrateOptions& options);

}  // namespace decal

// What `decal calibrate` is asked to do, and the one place where that request is checked.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace decal {

struct LmOptions;

struct CalibrateOptions {
  std::string method = "decoupled";      // decoupled | zhang
  std::string correction = "projective"; // projective | paper (decoupled only)
  // empty: the method's default model (core/camera/registry.h); "auto": chosen among
  // auto_candidates() by held-out error (core/calibrate/model_select.h), `method` then ignored.
  std::string model;
  bool refine = true;                    // decoupled: the final joint refinement
  double cai_deg = 25.0;                 // paper correction: central-area incidence
  std::optional<double> focal_px;        // known focal length, if given
  double focal_weight = 0.0;             // projective correction: J_FL regulariser weight (0 = off)
  bool reject_outliers = true;
  bool board_warp = false;               // refine the board's bow (core/board_warp.h) in the final LM
  // --model auto: estimate the bow only when the held-out error says so (board_warp ignored).
  bool select_board_warp = false;
  // A screening solve of --model auto: looser LM stops, fewer iterations.
  bool loose = false;
  // --for (core/calibrate/consumers.h): --model auto chooses among these models only (empty: all).
  std::vector<std::string> auto_models;
};

// The word of --model that asks for the data's choice.
inline constexpr const char* kAutoModel = "auto";
bool is_auto_model(const CalibrateOptions& options);
// A screening solve's LM stops (options.loose): relative decrease 1e-6, 30 iterations.
void loosen(LmOptions& lm);

// Throws InputError, naming the flag, for an unknown method, correction or model, a model the
// method cannot use, a value out of range or a combination that cannot be honoured.
void validate_options(const CalibrateOptions& options);

// The model the options ask for: --model, else the method's default (not for --model auto).
std::string chosen_model(const CalibrateOptions& options);

}  // namespace decal

// mrcal's fit of the same corners: either read from a .cameramodel file, or computed by
// running mrcal-calibrate-cameras (mrcal 2.2, Debian's /usr/bin/python3) in a temporary
// directory. The RMS reprojection error is recomputed from the model's
// optimization_inputs with decal's definition, sqrt(sum |e|^2 / N) over the N corners mrcal
// kept (mrcal's own "RMS error" divides by the number of scalar measurements instead).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/observations.h"
#include "validate/projector.h"

namespace decal::validate {

// Where mrcal is. Defaults /usr/bin/python3 and /usr/bin/mrcal-calibrate-cameras; the
// environment variables DECAL_MRCAL_PYTHON and DECAL_MRCAL_CALIBRATE override them.
// timeout_seconds bounds every run of them (0 = none; decal validate --mrcal-timeout).
struct MrcalTools {
  std::string python = "/usr/bin/python3";
  std::string calibrate = "/usr/bin/mrcal-calibrate-cameras";
  double timeout_seconds = 0;
};
MrcalTools mrcal_tools_from_env();

struct ResidualStats {
  double rms_px = 0;  // over mrcal's inliers, per corner (2-D)
  int inliers = 0, outliers = 0;
  double object_spacing = 0;  // the solve's calibration_object_spacing, in the model's length unit
};

struct MrcalFit {
  std::unique_ptr<Projector> projector;
  std::string model_text;                  // the .cameramodel text
  std::string source;                      // file path, or "mrcal-calibrate-cameras"
  std::string command;                     // the command that ran, shell-quoted
  std::optional<ResidualStats> residuals;  // from optimization_inputs, when present
  std::optional<double> reported_rms_px;   // mrcal-calibrate-cameras' own "## RMS error"
  // mrcal's board deflection (calobject_warp: the parabolic bow along the board's x and y), when
  // the model says it was solved for; decal's models assume a flat board. In the model's length
  // unit, which is whatever unit mrcal was given the object spacing in.
  std::optional<cv::Vec2d> calobject_warp;
  // That object spacing (the model's unit): from the stored solve, else from the
  // "--object-spacing" of the command line mrcal-calibrate-cameras writes into the model.
  std::optional<double> object_spacing;
};

// Metres per length unit of an mrcal model whose object spacing is `model_spacing`, for the
// board given to decal: the board's spacing in metres over the model's, taken as the nearest
// of m, cm, mm, in when within a factor 1.5 of it (else empty: the two do not describe the same
// board). A board from --object-points is measured by its first two corners.
std::optional<double> metres_per_model_unit(double model_spacing, const Board& board);

// What mrcal-calibrate-cameras needs. The board must be equally spaced (mrcal takes only
// --object-spacing); a board from --object-points gives InputError.
struct MrcalRunRequest {
  Board board;
  std::vector<Observations> corners;
  cv::Size image_size;
  std::string lensmodel;
  double focal_px = 0;
  bool flat_board = false;  // --skip-calobject-warp-solve: the board flat, as decal assumes
};

// Runs mrcal-calibrate-cameras. The corners are written to DIR/corners.vnl with the images
// renamed frame00000.png, frame00001.png, ... (mrcal needs names "prefix NUMBER suffix"
// and one glob per camera) and the glob 'frame*.png'. Spacing in metres.
// Missing mrcal or a failed run -> InputError carrying mrcal's own last message line.
MrcalFit run_mrcal_calibrate(const MrcalRunRequest& request, const MrcalTools& tools);

// Reads a .cameramodel with libmrcal; residuals from its optimization_inputs when the file
// has them and mrcal's Python is there (else left empty, with `why`).
MrcalFit read_mrcal_fit(const std::string& path, const MrcalTools& tools, std::string* why = nullptr);

// RMS of a .cameramodel's stored solve (needs /usr/bin/python3 + mrcal). Empty when the
// file has no optimization_inputs or Python fails; `why` says which.
std::optional<ResidualStats> cameramodel_residuals(const std::string& path, const MrcalTools& tools,
                                                   std::string* why = nullptr);

std::string shell_quote(const std::vector<std::string>& argv);

}  // namespace decal::validate

// decal validate: cross-check a calibration against mrcal's fit of the same corners
// (docs/results.md, "Cross-check with mrcal"; validate/README.md).
//
//   model to check   decal YAML (native model) or any mrcal .cameramodel   -> m0
//   mrcal's fit      --mrcal-model FILE, or mrcal-calibrate-cameras run     -> m1
//   imager figure    projection_diff(m0, m1) with mrcal's defaults (60-wide grid, rotation
//                    fitted in the central focus circle), RMS/max over every cell:
//                    comparable with mrcal.projection_diff(use_uncertainties=False)
//   observed figure  the same with the rotation fitted on the cells inside the convex hull
//                    of the observed corners, RMS/max over those cells: the verdict's figure
//   verdict          pass when observed RMS <= tolerance_px and at most 5 % of the observed
//                    cells lack a difference (a model failed to unproject/project there)
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibrate/mrcal_check.h"
#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"
#include "validate/mrcal_fit.h"

namespace decal::validate {

// The request of tool/validate.cc with the paths of mrcal's tools (from the environment).
struct ValidateOptions : MrcalCheckRequest {
  MrcalTools tools;
};

struct ValidationResult {
  std::string calib_path, calib_lensmodel;
  std::string mrcal_source, mrcal_lensmodel, mrcal_command;
  cv::Size image_size;
  int views = 0, corners = 0;

  DiffGrid imager_diff, observed_diff;
  DiffStats imager, observed;
  ObservedRegion region;
  std::vector<bool> observed_cells;

  std::optional<double> decal_rms_px, mrcal_rms_px, mrcal_reported_rms_px;
  std::optional<int> mrcal_inliers, mrcal_outliers;
  std::optional<cv::Vec2d> mrcal_calobject_warp_mm;  // mrcal's board bow (x, y), when solved and its unit known
  bool mrcal_flat_board = false;
  cv::Vec4d calib_fxycxy, mrcal_fxycxy;  // delta_* = calib - mrcal

  double tolerance_px = 0.5;
  bool pass = false;
  std::vector<std::string> plots;
  std::vector<std::string> notes;  // warnings worth keeping in the report
};

// Computes everything, writes --report and --plots. Does not throw on a failed verdict
// (the caller turns !pass into GateFailure); InputError / NumericalError as usual.
ValidationResult run_validation(const ValidateOptions& options);

std::string format_validation_json(const ValidationResult& r);
std::string summary_line(const ValidationResult& r);

}  // namespace decal::validate

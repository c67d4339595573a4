// A calibration's figures on corners it was not fitted to, as decal calibrate adds them to
// its outputs: the held-out error on --test-corners (core/calibrate/heldout.h: test_rms,
// test_rms_all, test_outliers) and --cross-validate's halves (core/calibrate/cross_validate.h:
// cross_validation). The corner files are checked as the training's (corner_checks below),
// a test file may hold a single view.
#pragma once
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibrate/options.h"
#include "core/camera/calibration.h"
#include "core/io/corners_io.h"
#include "core/observations.h"

namespace decal {

// What a calibration asks of its corner files: every corner on the imager of `image_size`,
// and kMinCornersProjective per view for the decoupled method's correction.
CornersReadOptions corner_checks(cv::Size image_size, const std::string& method, bool warn_skipped);

struct OutOfSample {
  std::optional<std::string> test_corners_path;  // --test-corners FILE
  bool cross_validate = false;                   // --cross-validate
  bool warn_skipped = true;                      // the test file's skipped images on stderr
};

// Adds the figures `what` asks for to `cal`, calibrated from `obs` with `options`. Throws as
// read_corners_vnl, heldout_reprojection and cross_validate do, in that order.
void add_out_of_sample(Calibration& cal, const Board& board, const Observations& obs, cv::Size image_size,
                       const CalibrateOptions& options, const OutOfSample& what);

}  // namespace decal

#include "core/calibrate/out_of_sample.h"

#include "core/calibrate/cross_validate.h"
#include "core/calibrate/heldout.h"

namespace decal {

CornersReadOptions corner_checks(cv::Size image_size, const std::string& method, bool warn_skipped) {
  CornersReadOptions opt;
  opt.warn_skipped = warn_skipped;
  opt.image_size = image_size;
  if (method == "decoupled") opt.min_corners_per_view = kMinCornersProjective;
  return opt;
}

void add_out_of_sample(Calibration& cal, const Board& board, const Observations& obs, cv::Size image_size,
                       const CalibrateOptions& options, const OutOfSample& what) {
  if (what.test_corners_path) {
    CornersReadOptions topt = corner_checks(image_size, "", what.warn_skipped);
    topt.min_views = 1;
    const Observations test = read_corners_vnl(*what.test_corners_path, board.width, board.height, topt);
    const HeldOut h = heldout_reprojection(cal, board, test);
    cal.test_rms = h.rms_px;
    cal.test_rms_all = h.rms_all_px;
    cal.test_outliers = h.outliers;
  }
  if (what.cross_validate) cal.cross_validation = cross_validate(board, obs, image_size, options, cal).figures;
}

}  // namespace decal

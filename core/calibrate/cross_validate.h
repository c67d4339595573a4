// --cross-validate: how much of a calibration is the lens and how much the particular views.
// The views are split into two halves (even and odd positions in the corner files), each
// half calibrated with the main run's options and its method and model (a model the main
// run chose itself is reused, not chosen again), and
//   halves_diff_rms_px, _max_px  the two models' projection difference over the observed
//       region (the convex hull of every detected corner), after the rotation that best
//       aligns them (core/calibrate/projection_diff.h, as mrcal's projection_diff with the
//       observed region as its focus: 60-wide grid, cells inside the hull), on rays, so
//       that corners at and past 90 degrees count;
//   heldout_rms_px  each half's model tested on the other half's corners
//       (core/calibrate/heldout.h), the RMS over both tests' inlier corners.
// For a model that follows the lens the halves differ by what the corners' noise gives
// (linear in it; on simulated data about half the whole set's median projection 1-sigma,
// core/calibrate/uncertainty.h); a model that cannot follow the lens differs by more, since
// each half bends its misfit towards its own views.
#pragma once
#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/calibrate/heldout.h"
#include "core/calibrate/options.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct CrossValidationRun {
  Calibration::CrossValidation figures;
  Calibration even, odd;              // the halves' calibrations
  HeldOut even_on_odd, odd_on_even;   // each half's model on the other's corners
  int diff_cells = 0;                 // grid cells of the observed region with a difference
};

// The halves of `obs` (at least 3 views each, else InputError), calibrated with `options`
// but method and model taken from `main`. A half that cannot hold the model (its calibration
// fails numerically) is reported, not thrown: figures.failure names it and says why, the
// figures are NaN and the halves' calibrations left empty.
CrossValidationRun cross_validate(const Board& board, const Observations& obs, cv::Size image_size,
                                  const CalibrateOptions& options, const Calibration& main);

}  // namespace decal

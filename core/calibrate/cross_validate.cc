#include "core/calibrate/cross_validate.h"

#include <cmath>
#include <optional>
#include <string>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/observed_region.h"
#include "core/calibrate/projection_diff.h"
#include "core/calibrate/projector.h"
#include "core/error.h"

namespace decal {

namespace {

Observations half_of(const Observations& obs, int parity) {
  Observations h;
  h.width = obs.width;
  h.height = obs.height;
  for (size_t v = parity; v < obs.views.size(); v += 2) h.views.push_back(obs.views[v]);
  return h;
}

// The half's calibration, or nullopt with `failure` saying why it could not hold the model.
std::optional<Calibration> calibrate_half(const Board& board, const Observations& half, cv::Size image_size,
                                          const CalibrateOptions& options, const char* which, std::string& failure) {
  try {
    return calibrate(board, half, image_size, options);
  } catch (const NumericalError& e) {
    failure += (failure.empty() ? "" : "; ") + std::string("the ") + which + " views (" + std::to_string(half.views.size()) + "): " + e.what();
    return std::nullopt;
  }
}

}  // namespace

CrossValidationRun cross_validate(const Board& board, const Observations& obs, cv::Size image_size,
                                  const CalibrateOptions& options, const Calibration& main) {
  constexpr size_t kMinViewsPerHalf = 3;
  if (obs.views.size() < 2 * kMinViewsPerHalf)
    throw InputError("--cross-validate: needs at least " + std::to_string(2 * kMinViewsPerHalf) + " views (got " +
                     std::to_string(obs.views.size()) + ")");
  CalibrateOptions o = options;
  o.method = main.method;
  if (main.camera.distortion) o.model = main.camera.distortion->name();
  const Observations even = half_of(obs, 0), odd = half_of(obs, 1);
  CrossValidationRun run;
  std::string failure;
  std::optional<Calibration> even_cal = calibrate_half(board, even, image_size, o, "even", failure);
  std::optional<Calibration> odd_cal = calibrate_half(board, odd, image_size, o, "odd", failure);
  if (!even_cal || !odd_cal) {  // reported, not fatal: the main calibration stands
    run.figures = Calibration::CrossValidation{NAN, NAN, NAN, failure};
    return run;
  }
  run.even = std::move(*even_cal);
  run.odd = std::move(*odd_cal);

  const auto p0 = make_decal_projector(run.even), p1 = make_decal_projector(run.odd);
  DiffOptions d;
  const ImagerGrid grid = sample_imager(d.gridn_width, d.gridn_height, image_size);
  d.fit_cells = cells_inside(grid, observed_region({obs}));
  const DiffStats s = diff_stats(projection_diff(*p0, *p1, d), &*d.fit_cells);
  if (s.cells == 0) {
    run.figures = Calibration::CrossValidation{NAN, NAN, NAN, "the halves' models share no point of the observed region"};
    return run;
  }
  run.diff_cells = s.cells;
  run.figures.halves_diff_rms_px = s.rms;
  run.figures.halves_diff_max_px = s.max;

  try {
    run.even_on_odd = heldout_reprojection(run.even, board, odd);
    run.odd_on_even = heldout_reprojection(run.odd, board, even);
  } catch (const NumericalError& e) {
    run.figures.heldout_rms_px = NAN;
    run.figures.failure = std::string("a half's model on the other half: ") + e.what();
    return run;
  }
  const HeldOut& a = run.even_on_odd;
  const HeldOut& b = run.odd_on_even;
  const int n = a.inliers() + b.inliers();
  run.figures.heldout_rms_px =
      n > 0 ? std::sqrt((a.inliers() * a.rms_px * a.rms_px + b.inliers() * b.rms_px * b.rms_px) / n) : NAN;
  return run;
}

}  // namespace decal

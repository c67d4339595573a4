#include "validate/validate.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/error.h"
#include "validate/diff_plot.h"
#include "validate/lensmodel_choice.h"

namespace decal::validate {
namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

ValidationResult run_validation(const ValidateOptions& opt) {
  if (opt.corners_paths.empty()) throw InputError("decal validate: missing --corners FILE");
  if (!(opt.tolerance_px > 0)) throw InputError("decal validate: --tolerance-px must be positive");
  ValidationResult r;
  r.tolerance_px = opt.tolerance_px;
  r.image_size = opt.image_size;
  r.calib_path = opt.calib_path;

  LoadedModel m0 = load_model(opt.calib_path);
  if (m0.projector->imager_size() != opt.image_size)
    throw InputError(opt.calib_path, 0,
                     "model's image size " + size_text(m0.projector->imager_size()) + " differs from --image-size " +
                         size_text(opt.image_size));
  r.calib_lensmodel = m0.projector->lensmodel();
  r.calib_fxycxy = m0.projector->fxycxy();
  r.decal_rms_px = m0.reprojection_rms_px;
  if (m0.is_cameramodel && !r.decal_rms_px) {
    std::string why;
    if (auto s = cameramodel_residuals(opt.calib_path, opt.tools, &why)) r.decal_rms_px = s->rms_px;
    else r.notes.push_back("decal_rms_px unavailable: " + why);
  }

  std::vector<Observations> sets;
  for (const std::string& p : opt.corners_paths) {
    sets.push_back(read_corners_vnl(p, opt.board.width, opt.board.height));
    for (const View& v : sets.back().views) {
      ++r.views;
      r.corners += v.count_present();
    }
  }

  MrcalFit fit;
  if (opt.mrcal_model_path) {
    if (opt.lensmodel) throw InputError("decal validate: give --mrcal-model or --lensmodel, not both");
    std::string why;
    fit = read_mrcal_fit(*opt.mrcal_model_path, opt.tools, &why);
    if (!fit.residuals) r.notes.push_back("mrcal_rms_px unavailable: " + why);
  } else {
    MrcalRunRequest req;
    req.board = opt.board;
    req.corners = sets;
    req.image_size = opt.image_size;
    req.lensmodel = opt.lensmodel ? *opt.lensmodel : default_mrcal_lensmodel(*m0.projector);
    const cv::Vec4d f = m0.projector->fxycxy();
    req.focal_px = std::isfinite(f[0] + f[1]) ? (f[0] + f[1]) / 2 : 0;
    req.flat_board = opt.mrcal_flat_board;
    fit = run_mrcal_calibrate(req, opt.tools);
  }
  if (fit.projector->imager_size() != opt.image_size)
    throw InputError(fit.source, 0,
                     "mrcal model's imagersize " + size_text(fit.projector->imager_size()) +
                         " differs from --image-size " + size_text(opt.image_size));
  r.mrcal_source = fit.source;
  r.mrcal_command = fit.command;
  r.mrcal_lensmodel = fit.projector->lensmodel();
  r.mrcal_fxycxy = fit.projector->fxycxy();
  r.mrcal_reported_rms_px = fit.reported_rms_px;
  if (fit.calobject_warp) {
    // mrcal's lengths are in the unit its object spacing was given in (metres when decal ran
    // it; a model solved with --object-spacing 25 is in mm).
    const auto unit_m = fit.object_spacing ? metres_per_model_unit(*fit.object_spacing, opt.board) : std::nullopt;
    if (unit_m)
      r.mrcal_calobject_warp_mm = *fit.calobject_warp * (*unit_m * 1e3);
    else
      r.notes.push_back("mrcal's board bow (calobject_warp) is not reported: the model's length unit is unknown (" +
                        (fit.object_spacing ? "its object spacing " + short_number(*fit.object_spacing) +
                                                  " matches the board's spacing in no unit"
                                            : std::string("no object spacing in the model")) +
                        ")");
  }
  r.mrcal_flat_board = opt.mrcal_flat_board;
  if (fit.residuals) {
    r.mrcal_rms_px = fit.residuals->rms_px;
    r.mrcal_inliers = fit.residuals->inliers;
    r.mrcal_outliers = fit.residuals->outliers;
  }

  // mrcal-compatible figure: mrcal's defaults.
  r.imager_diff = projection_diff(*m0.projector, *fit.projector, DiffOptions{});
  r.imager = diff_stats(r.imager_diff);

  // Observed-region figure: rotation fitted on, and statistics over, the observed cells.
  r.region = observed_region(sets);
  const ImagerGrid grid = sample_imager(DiffOptions{}.gridn_width, std::nullopt, opt.image_size);
  r.observed_cells = cells_inside(grid, r.region);
  DiffOptions observed;
  observed.fit_cells = r.observed_cells;
  r.observed_diff = projection_diff(*m0.projector, *fit.projector, observed);
  r.observed = diff_stats(r.observed_diff, &r.observed_cells);
  // A model that cannot project where the data was is not validated there: more than 5 %
  // of the observed cells missing fails the verdict whatever the RMS of the others.
  const int observed_total = r.observed.cells + r.observed.missing;
  const bool too_many_missing = r.observed.missing > 0.05 * observed_total;
  if (r.observed.missing > 0)
    r.notes.push_back(std::to_string(r.observed.missing) + " of " + std::to_string(observed_total) +
                      " observed cells have no difference (a model failed to unproject or project there)");
  r.pass = std::isfinite(r.observed.rms) && r.observed.rms <= opt.tolerance_px && !too_many_missing;
  // A bowed board is one cause of a difference that no lens model explains: mrcal fits the
  // bow (by default), decal only with --board-warp. Measured on samples/fisheye-jy: mrcal
  // finds 0.47 mm; decal flat vs mrcal 1.57 px, both flat 0.27 px, both bowed 0.62 px.
  if (r.mrcal_calobject_warp_mm && cv::norm(*r.mrcal_calobject_warp_mm) > 0.1) {
    char mm[32];
    std::snprintf(mm, sizeof mm, "%.2f", cv::norm(*r.mrcal_calobject_warp_mm));
    r.notes.push_back(std::string("mrcal estimates the board bowed by ") + mm +
                      " mm (calobject_warp): a calibration that takes the board as flat differs from it by that; "
                      "decal calibrate --board-warp estimates the bow, --mrcal-flat-board compares the lens models "
                      "alone");
  }

  if (opt.plots_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*opt.plots_dir, ec);
    if (ec) throw InputError(*opt.plots_dir, 0, "cannot create directory: " + ec.message());
    // The scale tops at the observed region's largest difference, but at no less than a
    // quarter of the tolerance (so that differences far inside it do not look alarming).
    const double vmax =
        nice_ceiling(std::max(opt.tolerance_px / 4, std::isfinite(r.observed.max) ? r.observed.max : 0.0));
    DiffPlotOptions po;
    po.vmax_px = vmax;
    po.title = "|q_mrcal - q_calib| px; rotation fitted on the observed region (white): RMS " +
               short_number(r.observed.rms) + ", max " + short_number(r.observed.max);
    const std::string p1 = *opt.plots_dir + "/validate_diff_observed.png";
    write_diff_heatmap(p1, r.observed_diff, r.region, po);
    po.title = "|q_mrcal - q_calib| px; mrcal's default fit in the dashed circle: RMS " + short_number(r.imager.rms) +
               ", max " + short_number(r.imager.max);
    po.show_focus_circle = true;
    const std::string p2 = *opt.plots_dir + "/validate_diff_imager.png";
    write_diff_heatmap(p2, r.imager_diff, r.region, po);
    const std::string p3 = *opt.plots_dir + "/mrcal_fit.cameramodel";
    write_file_atomic(p3, fit.model_text);
    r.plots = {p1, p2, p3};
  }
  if (opt.report_path) write_file_atomic(*opt.report_path, format_validation_json(r));
  return r;
}

}  // namespace decal::validate

// Entry point of libdecal_validate.so for the decal executable, which loads this library
// (and mrcal with it) only when `decal validate` runs (core/os/plugin.h). Exceptions
// (InputError, NumericalError) pass through: both sides share libdecal_core and libstdc++.
extern "C" void decal_validate_entry(const decal::MrcalCheckRequest* request, decal::MrcalCheckVerdict* verdict) {
  decal::validate::ValidateOptions options;
  static_cast<decal::MrcalCheckRequest&>(options) = *request;
  options.tools = decal::validate::mrcal_tools_from_env();
  options.tools.timeout_seconds = options.mrcal_timeout_seconds;
  const decal::validate::ValidationResult result = decal::validate::run_validation(options);
  verdict->pass = result.pass;
  verdict->observed_rms_px = result.observed.rms;
  verdict->summary = decal::validate::summary_line(result);
}

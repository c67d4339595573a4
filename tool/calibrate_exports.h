// decal calibrate's --for and the exports' fit errors: which models --model auto may choose
// (core/calibrate/consumers.h), the stdout line of each export that is a fit, the stderr
// warning of each that is worse than the corners' residuals, and the figure
// --max-export-error judges (core/calibrate/export_fit.h).
#pragma once
#include <string>
#include <vector>

#include "core/calibrate/consumers.h"
#include "core/calibrate/export_fit.h"
#include "core/calibrate/options.h"
#include "tool/args.h"

namespace decal::tool {

// --for's consumers (empty without --for); with --model auto, opt.auto_models becomes the
// models all of them load exactly. Throws InputError when they share none.
std::vector<Consumer> apply_for(const Args& a, CalibrateOptions& opt);

// Sets cal.worst_export_fit_px: the largest max error of `fits` of `consumers` (all without --for).
void judge_export_fits(Calibration& cal, const std::vector<ExportFit>& fits, const std::vector<Consumer>& consumers);

// stderr: one warning per export of `consumers` (all without --for) that misleads.
void warn_export_fits(const Calibration& cal, const std::vector<ExportFit>& fits, const std::vector<Consumer>& consumers);

// stdout: one line per export worth stating; with --for under --model auto, what it gave up.
void print_export_fits(const Calibration& cal, const std::vector<ExportFit>& fits);

}  // namespace decal::tool

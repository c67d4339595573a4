// The quality gates of decal calibrate (and of every camera of decal batch): judged after
// the outputs are written, a failed one ends the run with GateFailure (exit 1).
//   --max-rms PX          avg_reprojection_error (Calibration::rms) <= PX, PX > 0
//   --max-uncertainty PX  the median projection 1-sigma over the observed region
//                         (projection_uncertainty_px[1]) <= PX, PX > 0
//   --min-coverage F      imager_coverage >= F, F in [0, 1]
//   --max-export-error PX the largest max fit error of the exports judged
//                         (worst_export_fit_px, core/calibrate/export_fit.h) <= PX, PX > 0
// A figure that was not computed fails its gate.
#pragma once
#include <string>
#include <vector>

#include "core/camera/calibration.h"

namespace decal {

enum class Gate { MaxRms, MaxUncertainty, MinCoverage, MaxExportError };
constexpr Gate kGates[] = {Gate::MaxRms, Gate::MaxUncertainty, Gate::MinCoverage, Gate::MaxExportError};  // the order judged

// The gate's flag without its "--": "max-rms", "max-uncertainty", "min-coverage", "max-export-error".
const char* gate_flag(Gate gate);

struct GateLimit {
  Gate gate;
  double limit;
};

// Throws InputError "--FLAG: must be ..." when `limit` is outside the gate's domain (above).
void check_gate_limit(const GateLimit& limit);

// One message per gate of `limits` that `cal` fails ("quality gate failed: ..."), in kGates'
// order; empty when it passes them all.
std::vector<std::string> failed_gates(const Calibration& cal, const std::vector<GateLimit>& limits);

// Throws GateFailure when `cal` fails any of `limits`: its message holds every failed gate,
// one line each (failed_gates), which main() prints as one "decal: " line each.
void judge_gates(const Calibration& cal, const std::vector<GateLimit>& limits);

}  // namespace decal

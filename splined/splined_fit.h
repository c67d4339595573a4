// The fit of core/calibrate/splined_fit.h on libmrcal (dense Levenberg-Marquardt; see the .cc).
#pragma once
#include "core/calibrate/splined_fit.h"

namespace decal::splined {

// Throws NumericalError when libmrcal rejects the configuration or a projection fails.
SplinedFit fit_splined(const SplinedFitProblem& problem);

}  // namespace decal::splined

// The module's entry point for core/calibrate/splined_fit.cc.
extern "C" void decal_splined_fit_entry(const decal::SplinedFitProblem* problem, decal::SplinedFit* fit);

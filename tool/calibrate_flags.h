// The flags of decal calibrate, one table for calibrate and batch: those that say how to
// calibrate (board, method, model, gates, --cross-validate) are also batch's, which passes
// them to every camera's calibrate; the others name one camera's inputs and outputs.
#pragma once
#include <vector>

#include "tool/args.h"

namespace decal::tool {

// The flags batch forwards to every camera's calibrate, in the order it passes them.
const std::vector<FlagSpec>& calibration_flags();

// Every flag of decal calibrate: calibration_flags() and one camera's inputs and outputs.
std::vector<FlagSpec> calibrate_flags();

}  // namespace decal::tool

// Writes the outputs of `decal simulate` into a directory (created if missing):
//   corners.vnl       training views' observed corners (mrcal's format, core/io/corners_io.h)
//   test-corners.vnl  test views' observed corners (only when there are test views; else an old one is removed)
//   truth.yaml        core/sim/truth_io.h
// The files are written all or none (core/io/atomic_file.h): staged into the caller's open
// OutputTransaction (committed by the caller), else into one of its own. The first comment
// line of the .vnl files and the truth's `generator` key record `generator` (the command
// line and seed).
#pragma once
#include <string>

#include "core/sim/simulate.h"

namespace decal {

// Throws InputError naming the directory or file that cannot be created or written.
void write_simulation(const std::string& dir, const Simulation& sim, const std::string& generator);

}  // namespace decal

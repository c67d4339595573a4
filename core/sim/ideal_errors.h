// How far corrected corners are from the simulator's ideal pin-hole corners K [R t] p: the
// measure of the point-correction accuracy table (bench/correction_bench.cc) and its tests.
//   raw = RMS |q_o - q_ideal|;
//   sim = the same after the one similarity q -> a q + b (a complex: scale and rotation about
//         the image, b a translation) fitted by least squares over all the corners: the
//         freedom the corrections' gauge leaves (the undistorted image is defined up to the
//         focal scale, paper §III-F).
// Over the present corners whose incidence angle (from the ideal position, principal point
// and focal length of the truth) is at most max_deg, in the views use_view marks (all
// when null).
#pragma once
#include <vector>

#include "core/observations.h"
#include "core/sim/simulate.h"

namespace decal {

struct IdealErrors {
  double raw = 0, sim = 0;
};

IdealErrors ideal_errors(const Observations& corrected, const Simulation& sim, double max_deg = 90,
                         const std::vector<bool>* use_view = nullptr);

}  // namespace decal

// How much of the imager and of the lens's field the used corners cover (a calibration only
// holds where it was observed):
//   imager_coverage      fraction of the cells of a 10 x 10 grid over the image (cell (i, j)
//                        holds pixels x in [i W/10 - 0.5, (i+1) W/10 - 0.5)) with at least one
//                        used corner, among the cells where the lens has a projection (a cell
//                        counts when its centre or one of 8 points near its edges has a ray
//                        that projects, or it holds a corner): the parts of the imager past a
//                        fisheye's image circle are not left to cover;
//   incidence_range_deg  min and max angle between the optical axis and the used corners'
//                        camera-frame rays (the board points through the fitted poses).
#pragma once
#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

constexpr int kCoverageGrid = 10;

// Sets cal.imager_coverage and cal.incidence_range_deg from the corners cal.used_weights marks
// (obs: the calibration's views, cal.poses following them).
void fill_coverage(Calibration& cal, const Board& board, const Observations& obs);

}  // namespace decal

// Do the corners belong to this board? Corners of another board (wrong --board or
// --object-points) or not in board order make every later step fail with a message about
// the solver; this cheap check comes first.
//
// A homography board -> image fits any view of a planar board up to the lens distortion.
// Its RMS residual relative to the corners' RMS extent (measured): 0.007-0.034 on the
// bundled samples, 0.13 for the widest lens the simulator can image (stereographic
// f = 150 px on 640x480); 0.47-0.53 for 11x8 corners read as 22x4, 8x11 or 44x2, ~1 for
// shuffled corners. Above kMaxBoardMismatch a view does not match the board.
#pragma once
#include "core/board.h"
#include "core/observations.h"

namespace decal {

constexpr double kMaxBoardMismatch = 0.25;

// Throws InputError naming the first view whose corners do not match the board.
void refuse_board_mismatch(const Board& board, const Observations& obs);

}  // namespace decal

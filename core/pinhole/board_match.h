// Do the corners belong to this board? Corners of another board (wrong --board or
// --object-points) or not in board order make every later step fail with a message about
// the solver; this cheap check comes first.
//
// A homography board -> image fits any view of a planar board up to the lens distortion:
// its RMS residual relative to the corners' RMS extent stays small for the widest lens the
// simulator can image and is large for corners read with the wrong board or order
// (docs/results.md). Above kMaxBoardMismatch a view does not match the board.
#pragma once
#include "core/board.h"
#include "core/observations.h"

namespace decal {

constexpr double kMaxBoardMismatch = 0.25;

// Throws InputError naming the first view whose corners do not match the board.
void refuse_board_mismatch(const Board& board, const Observations& obs);

}  // namespace decal

// The object-points file of --object-points: '#' comment lines, then width*height lines
// "X Y" or "X Y 0" (the board's corners in row-major board order, in `unit`).
#pragma once
#include <string>

#include "core/board.h"

namespace decal {

// Reads it into a Board. Throws InputError("FILE:LINE: problem") on any malformed line,
// wrong count or two coincident points.
Board read_object_points(const std::string& path, int width, int height, const std::string& unit);

}  // namespace decal

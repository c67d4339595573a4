#include "core/board.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace decal {

namespace {
// Lines along direction (dr, dc) starting at every point whose predecessor is outside.
std::vector<std::vector<int>> lines_along(const Board& b, int dr, int dc) {
  std::vector<std::vector<int>> out;
  for (int r = 0; r < b.height; ++r)
    for (int c = 0; c < b.width; ++c) {
      const int pr = r - dr, pc = c - dc;
      if (pr >= 0 && pr < b.height && pc >= 0 && pc < b.width) continue;  // not a start
      std::vector<int> line;
      for (int rr = r, cc = c; rr >= 0 && rr < b.height && cc >= 0 && cc < b.width; rr += dr, cc += dc)
        line.push_back(b.index(rr, cc));
      if (line.size() >= 3) out.push_back(std::move(line));
    }
  return out;
}

}  // namespace

std::vector<std::vector<int>> Board::rows() const { return lines_along(*this, 0, 1); }
std::vector<std::vector<int>> Board::columns() const { return lines_along(*this, 1, 0); }
std::vector<std::vector<int>> Board::diagonals() const { return lines_along(*this, 1, 1); }
std::vector<std::vector<int>> Board::antidiagonals() const { return lines_along(*this, 1, -1); }

Board make_uniform_board(int width, int height, double spacing, const std::string& unit) {
  if (width < 2 || height < 2) throw InputError("--board: need at least 2x2 corners");
  if (!(spacing > 0)) throw InputError("--spacing: must be positive");
  metres_per_unit(unit);
  Board b;
  b.width = width;
  b.height = height;
  b.unit = unit;
  b.spacing = spacing;
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) b.points.emplace_back(c * spacing, r * spacing, 0.0);
  return b;
}

Board make_charuco_board(int squares_x, int squares_y, double square, double marker, const std::string& unit,
                         const std::string& dictionary) {
  if (squares_x < 3 || squares_y < 3 || squares_x > 1000 || squares_y > 1000)
    throw InputError("--board charuco:WxH: need 3..1000 squares per side");
  if (!(marker > 0) || !(marker < square))
    throw InputError("--marker: must be positive and smaller than the square (--spacing)");
  Board b = make_uniform_board(squares_x - 1, squares_y - 1, square, unit);
  b.charuco = CharucoLayout{squares_x, squares_y, marker, dictionary};
  return b;
}

double metres_per_unit(const std::string& unit) {
  if (unit == "mm") return 1e-3;
  if (unit == "cm") return 1e-2;
  if (unit == "m") return 1.0;
  if (unit == "in") return 0.0254;
  throw InputError("unknown length unit '" + unit + "' (expected mm, cm, m or in)");
}

}  // namespace decal

#include "core/board.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/bounded_line.h"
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

bool parse_number(const std::string& s, double* v) {
  // Decimal only: strtod would also take hex ("0x1p3"), "inf" and "nan".
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(*v);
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

std::pair<int, int> parse_board_size(const std::string& text, const std::string& flag) {
  const auto x = text.find('x');
  double w = 0, h = 0;
  if (x == std::string::npos || !parse_number(text.substr(0, x), &w) ||
      !parse_number(text.substr(x + 1), &h) || w != std::floor(w) || h != std::floor(h) ||
      text.find_first_not_of("0123456789x") != std::string::npos)
    throw InputError(flag + ": " + quote_input(text) + " is not of the form WxH (corners per row x rows)");
  if (w < 2 || h < 2 || w > 10000 || h > 10000 || w * h > 1e6)
    throw InputError(flag + ": " + quote_input(text) + " must have 2..10000 corners per side");
  return {static_cast<int>(w), static_cast<int>(h)};
}

double metres_per_unit(const std::string& unit) {
  if (unit == "mm") return 1e-3;
  if (unit == "cm") return 1e-2;
  if (unit == "m") return 1.0;
  if (unit == "in") return 0.0254;
  throw InputError("unknown length unit '" + unit + "' (expected mm, cm, m or in)");
}

std::pair<double, std::string> parse_length(const std::string& text, const std::string& flag) {
  for (const char* unit : {"mm", "cm", "in", "m"}) {
    const std::string u(unit);
    if (text.size() > u.size() && text.compare(text.size() - u.size(), u.size(), u) == 0) {
      double v = 0;
      if (!parse_number(text.substr(0, text.size() - u.size()), &v) || !(v > 0))
        throw InputError(flag + ": " + quote_input(text) + " is not a positive length");
      return {v, u};
    }
  }
  throw InputError(flag + ": " + quote_input(text) + " needs a unit suffix mm, cm, m or in (e.g. 19.8mm)");
}

Board read_object_points(const std::string& path, int width, int height, const std::string& unit) {
  metres_per_unit(unit);
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open object-points file");
  Board b;
  b.width = width;
  b.height = height;
  b.unit = unit;
  std::string line;
  std::vector<char> buf;
  long lineno = 0;
  std::vector<long> point_line;  // line of each point, for messages
  while (read_bounded_line(in, buf, line, kMaxLineBytes, path, lineno + 1)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte-order mark
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.size() != 2 && tok.size() != 3)
      throw InputError(path, lineno, "expected 'X Y' or 'X Y Z', got " + std::to_string(tok.size()) + " columns");
    double v[3] = {0, 0, 0};
    for (size_t k = 0; k < tok.size(); ++k)
      if (!parse_number(tok[k], &v[k]))
        throw InputError(path, lineno, quote_input(tok[k]) + " is not a finite number");
    if (tok.size() == 3 && v[2] != 0.0) throw InputError(path, lineno, "Z must be 0 (planar board)");
    if (static_cast<int>(b.points.size()) >= width * height)
      throw InputError(path, lineno, "more than " + std::to_string(width * height) + " points for a " +
                                         std::to_string(width) + "x" + std::to_string(height) + " board");
    b.points.emplace_back(v[0], v[1], 0.0);
    point_line.push_back(lineno);
  }
  if (static_cast<int>(b.points.size()) != width * height)
    throw InputError(path, std::max(lineno, 1L), "has " + std::to_string(b.points.size()) + " points, the " +
                                       std::to_string(width) + "x" + std::to_string(height) +
                                       " board needs " + std::to_string(width * height));
  // Any two coincident points make the board degenerate: sort, then compare neighbours.
  std::vector<size_t> order(b.points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](size_t i) { return std::make_pair(b.points[i].x, b.points[i].y); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return key(a) < key(c); });
  for (size_t k = 1; k < order.size(); ++k)
    if (key(order[k]) == key(order[k - 1])) {
      const size_t i = std::min(order[k], order[k - 1]), j = std::max(order[k], order[k - 1]);
      throw InputError(path, point_line[j], "point " + std::to_string(j + 1) + " coincides with point " +
                                                std::to_string(i + 1) + " (line " + std::to_string(point_line[i]) + ")");
    }
  return b;
}

}  // namespace decal

#include "core/io/object_points.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/io/bounded_line.h"
#include "core/error.h"

namespace decal {
namespace {
bool parse_number(const std::string& s, double* v) {
  // Decimal only: strtod would also take hex ("0x1p3"), "inf" and "nan".
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(*v);
}
}  // namespace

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

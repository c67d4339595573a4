#include "tool/args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "core/imaging/charuco.h"

namespace decal::tool {

Args::Args(const std::string& command, const std::vector<std::string>& argv,
           const std::vector<FlagSpec>& spec, bool allow_positionals)
    : command_(command) {
  const std::string hint = " (see 'decal help " + command + "')";
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "-o" || (a.size() > 2 && a.compare(0, 2, "--") == 0)) {
      const std::string name = a == "-o" ? "o" : a.substr(2);  // "-o OUT" (DESIGN.md) is the flag "o"
      const FlagSpec* s = nullptr;
      for (const auto& f : spec)
        if (f.name == name) s = &f;
      if (!s) throw InputError("decal " + command + ": unknown flag " + a + hint);
      if (values_.count(name) && !s->repeatable)
        throw InputError("decal " + command + ": flag " + a + " given twice" + hint);
      auto& vals = values_[name];
      if (s->values == 0) vals.push_back("1");
      for (int k = 0; k < s->values; ++k) {
        if (i + 1 >= argv.size() || (argv[i + 1].size() > 2 && argv[i + 1].compare(0, 2, "--") == 0))
          throw InputError("decal " + command + ": flag " + a + " needs " + std::to_string(s->values) +
                           (s->values == 1 ? " value" : " values") + hint);
        vals.push_back(argv[++i]);
      }
    } else if (allow_positionals) {
      positionals_.push_back(a);
    } else {
      throw InputError("decal " + command + ": unexpected argument '" + a + "'" + hint);
    }
  }
}

void Args::require(const std::string& name) const {
  if (!has(name))
    throw InputError("decal " + command_ + ": missing --" + name + " (see 'decal help " + command_ + "')");
}

std::string Args::get(const std::string& name) const {
  require(name);
  return values_.at(name).front();
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
  return has(name) ? values_.at(name).front() : fallback;
}

std::vector<std::string> Args::all(const std::string& name) const {
  return has(name) ? values_.at(name) : std::vector<std::string>{};
}

double Args::get_double(const std::string& name) const { return parse_double(get(name), "--" + name); }
double Args::get_double_or(const std::string& name, double fallback) const {
  return has(name) ? get_double(name) : fallback;
}
long Args::get_int(const std::string& name) const { return parse_int(get(name), "--" + name); }
long Args::get_int_or(const std::string& name, long fallback) const {
  return has(name) ? get_int(name) : fallback;
}

double parse_double(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    throw InputError(what + ": '" + text + "' is not a finite number");
  return v;
}

long parse_int(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw InputError(what + ": '" + text + "' is not an integer");
  return v;
}

std::pair<int, int> parse_size(const std::string& text, const std::string& what) {
  const auto x = text.find('x');
  if (x == std::string::npos) throw InputError(what + ": '" + text + "' is not of the form WxH");
  const long w = parse_int(text.substr(0, x), what);
  const long h = parse_int(text.substr(x + 1), what);
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000)
    throw InputError(what + ": '" + text + "' must be positive WxH");
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::vector<double> parse_list(const std::string& text, size_t n, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse_double(item, what));
  if (out.size() != n || (!text.empty() && text.back() == ','))
    throw InputError(what + ": '" + text + "' must be " + std::to_string(n) + " comma-separated numbers");
  return out;
}

std::vector<FlagSpec> board_flag_specs() {
  return {{"board"}, {"spacing"}, {"object-points"}, {"units"}, {"dictionary"}, {"marker"}};
}

namespace {
constexpr const char* kCharucoPrefix = "charuco:";

// --board charuco:WxH (W x H squares) --spacing SQUARE --marker LEN [--dictionary NAME].
Board charuco_board_from_args(const Args& args) {
  const std::string cmd = "decal " + args.command() + ": ";
  const auto [sx, sy] = parse_size(args.get("board").substr(std::string(kCharucoPrefix).size()), "--board charuco:WxH");
  if (args.has("object-points") || args.has("units"))
    throw InputError(cmd + "a ChArUco board is equally spaced: give --spacing LEN, not --object-points/--units");
  if (!args.has("spacing") || !args.has("marker"))
    throw InputError(cmd + "--board charuco:WxH needs --spacing LEN (the square's side) and --marker LEN (the marker's)");
  const auto [square, unit] = parse_length(args.get("spacing"));
  const auto [marker, marker_unit] = parse_length(args.get("marker"), "--marker");
  Board b = make_charuco_board(sx, sy, square, marker * metres_per_unit(marker_unit) / metres_per_unit(unit), unit,
                               args.get_or("dictionary", "DICT_4X4_50"));
  check_charuco_board(b);
  return b;
}
}  // namespace

Board board_from_args(const Args& args) {
  if (args.get("board").rfind(kCharucoPrefix, 0) == 0) return charuco_board_from_args(args);
  if (args.has("dictionary") || args.has("marker"))
    throw InputError("decal " + args.command() + ": --dictionary and --marker go with --board charuco:WxH");
  const auto [w, h] = parse_board_size(args.get("board"));
  if (args.has("object-points")) {
    if (args.has("spacing"))
      throw InputError("decal " + args.command() + ": give --spacing or --object-points, not both");
    return read_object_points(args.get("object-points"), w, h, args.get_or("units", "mm"));
  }
  if (!args.has("spacing"))
    throw InputError("decal " + args.command() + ": missing --spacing LEN or --object-points FILE");
  if (args.has("units"))
    throw InputError("decal " + args.command() + ": --units goes with --object-points; put the unit on --spacing");
  const auto [s, unit] = parse_length(args.get("spacing"));
  return make_uniform_board(w, h, s, unit);
}

}  // namespace decal::tool

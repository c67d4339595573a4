#include "tool/args.h"

#include <cerrno>
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "core/io/object_points.h"
#include "core/imaging/charuco.h"
#include "core/imaging/image_check.h"

namespace decal::tool {
namespace {
bool parse_decimal(const std::string& s, double* v) {
  // Decimal only: strtod would also take hex ("0x1p3"), "inf" and "nan".
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(*v);
}
}  // namespace

std::string flag_text(const std::string& name) { return name == "o" ? "-o" : "--" + name; }

Args::Args(const std::string& command, const std::vector<std::string>& argv,
           const std::vector<FlagSpec>& spec, bool allow_positionals)
    : command_(command) {
  const std::string hint = " (see 'decal help " + command + "')";
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg == "-o" || (arg.size() > 2 && arg.compare(0, 2, "--") == 0)) {
      // "--flag=value" is "--flag value"; "-o OUT" is the flag "o"
      const size_t eq = arg == "-o" ? std::string::npos : arg.find('=');
      const std::string a = arg.substr(0, eq);
      const std::string name = a == "-o" ? "o" : a.substr(2);
      const FlagSpec* s = nullptr;
      for (const auto& f : spec)
        if (f.name == name) s = &f;
      if (!s) throw InputError("decal " + command + ": unknown flag " + quote_input(a) + hint);
      if (values_.count(name) && !s->repeatable)
        throw InputError("decal " + command + ": flag " + a + " given twice" + hint);
      if (eq != std::string::npos && s->values != 1)
        throw InputError("decal " + command + ": flag " + a +
                         (s->values == 0 ? " takes no value" : " takes " + std::to_string(s->values) +
                                                                   " values: give them as " + a + " A B") +
                         hint);
      auto& vals = values_[name];
      if (s->values == 0) vals.push_back("1");
      if (eq != std::string::npos) {
        vals.push_back(arg.substr(eq + 1));
        continue;
      }
      for (int k = 0; k < s->values; ++k) {
        if (i + 1 >= argv.size() || (argv[i + 1].size() > 2 && argv[i + 1].compare(0, 2, "--") == 0))
          throw InputError("decal " + command + ": flag " + a + " needs " + std::to_string(s->values) +
                           (s->values == 1 ? " value" : " values") + hint);
        vals.push_back(argv[++i]);
      }
    } else if (allow_positionals) {
      positionals_.push_back(arg);
    } else {
      throw InputError("decal " + command + ": unexpected argument " + quote_input(arg) + hint);
    }
  }
}

void Args::require(const std::string& name) const {
  if (!has(name))
    throw InputError("decal " + command_ + ": missing " + flag_text(name) + " (see 'decal help " + command_ + "')");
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

double Args::get_double(const std::string& name) const { return parse_double(get(name), flag_text(name)); }
double Args::get_double_or(const std::string& name, double fallback) const {
  return has(name) ? get_double(name) : fallback;
}
long Args::get_int(const std::string& name) const { return parse_int(get(name), flag_text(name)); }
long Args::get_int_or(const std::string& name, long fallback) const {
  return has(name) ? get_int(name) : fallback;
}

// strtod's ERANGE is not an error by itself: it is also set on underflow ('1e-320' is a
// finite subnormal, '1e-400' rounds to 0); only an overflow to infinity is refused.
// Decimal only (no hex, no nan/inf words: strtod would take them).
double parse_double(const std::string& text, const std::string& what) {
  const bool decimal = !text.empty() && text.find_first_not_of("0123456789+-.eE") == std::string::npos;
  char* end = nullptr;
  const double v = decimal ? std::strtod(text.c_str(), &end) : 0.0;
  if (!decimal || end != text.c_str() + text.size() || !std::isfinite(v))
    throw InputError(what + ": " + quote_input(text) + " is not a finite number");
  return v;
}

long parse_int(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw InputError(what + ": " + quote_input(text) + " is not an integer");
  return v;
}

std::pair<int, int> parse_board_size(const std::string& text, const std::string& flag) {
  const auto x = text.find('x');
  double w = 0, h = 0;
  if (x == std::string::npos || !parse_decimal(text.substr(0, x), &w) ||
      !parse_decimal(text.substr(x + 1), &h) || w != std::floor(w) || h != std::floor(h) ||
      text.find_first_not_of("0123456789x") != std::string::npos)
    throw InputError(flag + ": " + quote_input(text) + " is not of the form WxH (corners per row x rows)");
  if (w < 2 || h < 2 || w > 10000 || h > 10000 || w * h > 1e6)
    throw InputError(flag + ": " + quote_input(text) + " must have 2..10000 corners per side");
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::pair<double, std::string> parse_length(const std::string& text, const std::string& flag) {
  for (const char* unit : {"mm", "cm", "in", "m"}) {
    const std::string u(unit);
    if (text.size() > u.size() && text.compare(text.size() - u.size(), u.size(), u) == 0) {
      double v = 0;
      if (!parse_decimal(text.substr(0, text.size() - u.size()), &v) || !(v > 0))
        throw InputError(flag + ": " + quote_input(text) + " is not a positive length");
      return {v, u};
    }
  }
  throw InputError(flag + ": " + quote_input(text) + " needs a unit suffix mm, cm, m or in (e.g. 19.8mm)");
}

std::pair<int, int> parse_size(const std::string& text, const std::string& what) {
  const auto x = text.find('x');
  if (x == std::string::npos) throw InputError(what + ": " + quote_input(text) + " is not of the form WxH");
  const long w = parse_int(text.substr(0, x), what);
  const long h = parse_int(text.substr(x + 1), what);
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000)
    throw InputError(what + ": " + quote_input(text) + " must be positive WxH");
  if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(kMaxImagePixels))
    throw InputError(what + ": " + quote_input(text) + " is more than decal's limit of " +
                     std::to_string(kMaxImagePixels / 1000000) + " Mpixel");
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::vector<double> parse_list(const std::string& text, size_t n, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse_double(item, what));
  if (out.size() != n || (!text.empty() && text.back() == ','))
    throw InputError(what + ": " + quote_input(text) + " must be " + std::to_string(n) + " comma-separated numbers");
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
  // "--spacing 25mm", or a bare number in the unit of --units ("--spacing 1 --units m")
  const std::string spacing = args.get("spacing");
  const bool has_suffix = !spacing.empty() && std::isalpha(static_cast<unsigned char>(spacing.back()));
  if (args.has("units") && has_suffix && parse_length(spacing).second != args.get("units"))
    throw InputError("decal " + args.command() + ": --spacing " + quote_input(spacing) + " and --units " +
                     quote_input(args.get("units")) + " give different units");
  if (args.has("units") && !has_suffix) metres_per_unit(args.get("units"));  // names the bad unit
  const auto [s, unit] = parse_length(has_suffix || !args.has("units") ? spacing : spacing + args.get("units"));
  return make_uniform_board(w, h, s, unit);
}

}  // namespace decal::tool

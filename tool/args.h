// A small strict flag parser shared by the sub-commands.
// Flags are "--name" followed by `values` arguments (0 for a switch); "-o" is the flag "o". A flag given twice
// is an error unless it is repeatable. Unknown flags and missing values -> InputError
// with a usage hint (exit 2).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/board.h"

namespace decal::tool {

struct FlagSpec {
  std::string name;     // without the leading "--"
  int values = 1;       // number of values that follow
  bool repeatable = false;
};

class Args {
 public:
  Args(const std::string& command, const std::vector<std::string>& argv,
       const std::vector<FlagSpec>& spec, bool allow_positionals = false);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  // First value of the flag; throws InputError if absent.
  std::string get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  // All values of all occurrences (for repeatable or multi-valued flags).
  std::vector<std::string> all(const std::string& name) const;
  double get_double(const std::string& name) const;
  double get_double_or(const std::string& name, double fallback) const;
  long get_int(const std::string& name) const;
  long get_int_or(const std::string& name, long fallback) const;
  void require(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  const std::string& command() const { return command_; }

 private:
  std::string command_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
};

// Strict number parsing: the whole text must be a finite number. Throws InputError
// "FLAG: 'TEXT' is not a number".
double parse_double(const std::string& text, const std::string& what);
long parse_int(const std::string& text, const std::string& what);
// "--board WxH" -> (W, H). Throws InputError naming `flag` on bad text.
std::pair<int, int> parse_board_size(const std::string& text, const std::string& flag = "--board");
// "19.8mm" -> (19.8, "mm"); accepted units mm, cm, m, in. Throws InputError.
std::pair<double, std::string> parse_length(const std::string& text, const std::string& flag = "--spacing");
// "W,H" / "WxH" helpers
std::pair<int, int> parse_size(const std::string& text, const std::string& what);  // "640x480"
std::vector<double> parse_list(const std::string& text, size_t n, const std::string& what);  // "1,2,3"

// BOARD flags: --board WxH and either --spacing LEN or --object-points FILE [--units U];
// or --board charuco:WxH (squares) --spacing SQUARE --marker LEN [--dictionary NAME].
std::vector<FlagSpec> board_flag_specs();
Board board_from_args(const Args& args);

}  // namespace decal::tool

// Sub-command registry of the decal executable. Each tool/<command>.cc registers one
// command at namespace scope:
//   static const bool registered = decal::tool::register_command({"map", "summary", kUsage, run});
// run() returns the exit code; it may throw decal::InputError (exit 2),
// decal::NumericalError (exit 3) or decal::GateFailure (exit 1), which main() reports.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace decal::tool {

struct Command {
  std::string name;
  std::string summary;  // one line for "decal help"
  std::string usage;    // full flag list for "decal help NAME"
  std::function<int(const std::vector<std::string>& args)> run;  // args after the command name
};

bool register_command(Command c);
const Command* find_command(const std::string& name);
std::vector<const Command*> all_commands();

}  // namespace decal::tool

// decal: sub-command dispatch, help, version, and the mapping of errors to exit codes.
#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <map>
#include <opencv2/core/utility.hpp>

#include "core/error.h"
#include "tool/command.h"

namespace decal::tool {
namespace {
std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}

void print_overview(std::ostream& out) {
  out << "decal " << DECAL_VERSION << " - calibration of wide-angle lens cameras\n\n"
      << "usage: decal COMMAND [FLAGS]\n\ncommands:\n";
  for (const Command* c : all_commands()) {
    std::string pad(c->name.size() < 12 ? 12 - c->name.size() : 1, ' ');
    out << "  " << c->name << pad << c->summary << "\n";
  }
  out << "\n'decal help COMMAND' (or 'decal COMMAND --help') lists the flags of a command; --flag=value\n"
         "is --flag value. Exit codes: 0 success, "
         "1 quality gate failed, 2 bad usage or input, 3 numerical failure.\n";
}
// OpenBLAS (loaded through OpenCV's liblapack) starts one worker thread per core when it
// is loaded, and they spin-wait: ~0.1 s of CPU per process (as much as a 15-view
// calibration) for nothing, since one decal process is one camera and batch runs
// processes side by side. Unless the user set OPENBLAS_NUM_THREADS, the workers are
// stopped and BLAS runs in the calling thread. OpenBLAS is not linked directly, so it is
// looked up at run time; without it nothing is done.
void single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS")) return;
  using SetThreads = void (*)(int);
  using Shutdown = int (*)();
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
  if (auto* stop = reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"))) stop();
}
// The promised single line, whatever a message holds: line breaks become spaces, and a
// message that quotes input without cutting it (quote_input) is cut at 1000 bytes.
std::string one_line(std::string msg) {
  for (char& c : msg)
    if (c == '\n' || c == '\r') c = ' ';
  constexpr size_t kMax = 1000;
  if (msg.size() > kMax) msg = msg.substr(0, kMax) + "... (" + std::to_string(msg.size()) + " bytes)";
  return msg;
}
}  // namespace

bool register_command(Command c) {
  registry()[c.name] = std::move(c);
  return true;
}

const Command* find_command(const std::string& name) {
  auto it = registry().find(name);
  return it == registry().end() ? nullptr : &it->second;
}

std::vector<const Command*> all_commands() {
  std::vector<const Command*> out;
  for (const auto& kv : registry()) out.push_back(&kv.second);
  return out;
}

}  // namespace decal::tool

int main(int argc, char** argv) {
  using namespace decal;
  using namespace decal::tool;
  cv::setNumThreads(1);  // determinism, and batch parallelism is ours to choose
  single_threaded_blas();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_overview(std::cerr);
    return kExitInput;
  }
  const std::string cmd = args[0];
  if (cmd == "--version" || cmd == "version") {
    std::cout << "decal " << DECAL_VERSION << "\n";
    return kExitOk;
  }
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    if (args.size() < 2) {
      print_overview(std::cout);
      return kExitOk;
    }
    const Command* c = find_command(args[1]);
    if (!c) {
      std::cerr << "decal: unknown command " << quote_input(args[1]) << " (see 'decal help')\n";
      return kExitInput;
    }
    std::cout << c->usage;
    return kExitOk;
  }
  const Command* c = find_command(cmd);
  if (!c) {
    std::cerr << "decal: unknown command " << quote_input(cmd) << " (see 'decal help')\n";
    return kExitInput;
  }
  // "decal COMMAND ... --help" (or -h) anywhere among the flags: that command's help
  for (size_t i = 1; i < args.size(); ++i)
    if (args[i] == "--help" || args[i] == "-h") {
      std::cout << c->usage;
      return kExitOk;
    }
  try {
    return c->run(std::vector<std::string>(args.begin() + 1, args.end()));
  } catch (const InputError& e) {
    std::cerr << "decal: " << one_line(e.what()) << "\n";
    return kExitInput;
  } catch (const NumericalError& e) {
    std::cerr << "decal: numerical failure: " << one_line(e.what()) << "\n";
    return kExitNumerical;
  } catch (const GateFailure& e) {
    // one line per failed gate (core/calibrate/gates.h)
    std::istringstream lines(e.what());
    for (std::string line; std::getline(lines, line);) std::cerr << "decal: " << one_line(line) << "\n";
    return kExitGate;
  } catch (const cv::Exception& e) {
    std::cerr << "decal: numerical failure in OpenCV: " << one_line(e.err) << "\n";
    return kExitNumerical;
  } catch (const std::exception& e) {
    std::cerr << "decal: internal error: " << one_line(e.what()) << "\n";
    return kExitNumerical;
  }
}

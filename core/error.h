// Error types of decal and the exit codes they map to (DESIGN.md "Exit codes").
//
//   InputError      -> exit 2: bad usage or bad input. what() is one line
//                      "FILE:LINE: problem" (or "problem" when no file is involved).
//   NumericalError  -> exit 3: degenerate views, no convergence.
//   GateFailure     -> exit 1: the run finished but a quality gate failed.
#pragma once
#include <stdexcept>
#include <string>

namespace decal {

enum ExitCode { kExitOk = 0, kExitGate = 1, kExitInput = 2, kExitNumerical = 3 };

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
  // "FILE:LINE: msg"; line <= 0 gives "FILE: msg".
  InputError(const std::string& file, long line, const std::string& msg)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + msg) {}
};

class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& msg) : std::runtime_error(msg) {}
};

class GateFailure : public std::runtime_error {
 public:
  explicit GateFailure(const std::string& msg) : std::runtime_error(msg) {}
};

}  // namespace decal

// Error types of decal and the exit codes they map to (README, "Exit codes and errors").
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

// Input text quoted in a message, cut to `max` bytes (at a UTF-8 character boundary) so
// that a huge token never becomes a huge stderr line: 'text' or 'text...' (N bytes).
inline std::string quote_input(const std::string& text, size_t max = 80) {
  if (text.size() <= max) return "'" + text + "'";
  size_t cut = max;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return "'" + text.substr(0, cut) + "...' (" + std::to_string(text.size()) + " bytes)";
}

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

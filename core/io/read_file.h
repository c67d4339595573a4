// A whole file as bytes: the one reader of files that are parsed from memory (YAML through
// cv::FileStorage's MEMORY mode, .cameramodel text, a subprocess's captured output).
#pragma once
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "core/error.h"

namespace decal {

// nullopt when the file cannot be opened.
inline std::optional<std::string> read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The text, or InputError naming the file.
inline std::string read_whole_file_or_throw(const std::string& path, const std::string& problem = "cannot open") {
  auto text = read_whole_file(path);
  if (!text) throw InputError(path, 0, problem);
  return std::move(*text);
}

}  // namespace decal

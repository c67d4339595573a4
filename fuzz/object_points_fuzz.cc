// libFuzzer target: read_object_points (core/io/object_points.h) on arbitrary bytes. The reader takes
// a path, so each input is written to a private temporary file first.
// It may only answer with a Board or InputError; anything else is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/board.h"
#include "core/io/object_points.h"
#include "core/error.h"

namespace {
std::string temp_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/decal-fuzz-object-points." + std::to_string(::getpid());
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = temp_path();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  // Sizes of the seeds (16x16 Zhang, 3x2 hand-made) and the smallest board.
  static const int kSizes[][2] = {{16, 16}, {3, 2}, {2, 2}};
  for (const auto& wh : kSizes) {
    try {
      const decal::Board b = decal::read_object_points(path, wh[0], wh[1], "mm");
      if (b.points.size() != static_cast<size_t>(wh[0] * wh[1])) __builtin_trap();
    } catch (const decal::InputError&) {
    }
  }
  std::remove(path.c_str());
  return 0;
}

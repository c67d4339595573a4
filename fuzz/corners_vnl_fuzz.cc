// libFuzzer target: parse_corners_vnl (core/io/corners_io.h) on arbitrary bytes.
// The parser may only answer with Observations or InputError; anything else (another
// exception, a sanitizer report, a crash) is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/io/corners_io.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Board sizes of the seed files (9x6 OpenCV samples, 10x10 mrcal, 3x2 hand-made) and
  // the smallest board; min_views 1 and 3 (the default).
  static const int kSizes[][2] = {{9, 6}, {10, 10}, {3, 2}, {2, 2}};
  for (const auto& wh : kSizes)
    for (int min_views : {1, 3}) {
      std::istringstream in(text);
      decal::CornersReadOptions options;
      options.min_views = min_views;
      options.warn_skipped = false;
      try {
        const decal::Observations obs = decal::parse_corners_vnl(in, "fuzz.vnl", wh[0], wh[1], options);
        // What was accepted must satisfy the documented invariants.
        for (const auto& v : obs.views)
          if (v.points.size() != static_cast<size_t>(wh[0] * wh[1]) || v.weights.size() != v.points.size())
            __builtin_trap();
        // and survive a write/read round trip.
        std::istringstream again(decal::format_corners_vnl(obs));
        decal::parse_corners_vnl(again, "roundtrip.vnl", wh[0], wh[1], options);
      } catch (const decal::InputError&) {
      }
    }
  return 0;
}

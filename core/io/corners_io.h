// mrcal's corners.vnl format (also written by mrgingham), read strictly.
//
//   ## comment lines
//   # filename x y level          <- the legend; nothing else is accepted
//   IMG x y level                 <- width*height consecutive rows per image, row-major
//   IMG - - -                     <- an image with no detection (skipped, with a warning)
// x y may be "- -" (corner not detected); level "-" -> weight 1, integer L -> 0.5^L,
// L < 0 -> missing (mrcal's rule). Every malformed input throws
// InputError("FILE:LINE: problem").
#pragma once
#include <iosfwd>
#include <string>

#include "core/observations.h"

namespace decal {

struct CornersReadOptions {
  int min_views = 3;          // fewer usable images -> InputError
  bool warn_skipped = true;   // "decal: warning: FILE: image X has no detection" on stderr
};

Observations read_corners_vnl(const std::string& path, int width, int height,
                              const CornersReadOptions& options = {});
// Same, from a stream; `name` is used in messages.
Observations parse_corners_vnl(std::istream& in, const std::string& name, int width, int height,
                               const CornersReadOptions& options = {});

// Text of a corners.vnl file (with the legend; full precision, %.17g). Missing points as
// "- - -"; weight w != 1 written as level round(-log2 w). `comment` lines go first as "## ...".
std::string format_corners_vnl(const Observations& obs, const std::string& comment = "");
// format + write_file_atomic
void write_corners_vnl(const std::string& path, const Observations& obs, const std::string& comment = "");

}  // namespace decal

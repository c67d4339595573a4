// mrcal's corners.vnl format (also written by mrgingham), read strictly.
//
//   ## comment lines
//   # filename x y level          <- the legend; nothing else is accepted
//   IMG x y level                 <- width*height consecutive rows per image, row-major
//   IMG - - -                     <- an image with no detection (skipped, with a warning)
// x y may be "- -" (corner not detected); integer level L -> weight 0.5^L; level "-" or
// L < 0 -> missing (mrcal's rule: '-' marks a corner to ignore, e.g. after
// mrcal-cull-corners). Every malformed input throws InputError("FILE:LINE: problem").
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "core/io/bounded_line.h"
#include "core/observations.h"

namespace decal {

// Resource limits (docs/formats.md, "Limits"): an input beyond them is refused before its memory is
// taken. Generous: real data sets are a few hundred views of at most a few hundred corners.
// (line length: kMaxLineBytes, core/io/bounded_line.h)
constexpr long kMaxViews = 100000;           // images in all the corner files of one run
constexpr long kMaxCornerRows = 10000000;    // corner rows in all the corner files of one run
// A view needs 4 detected corners (a homography) on at least 2 board rows and 2 columns;
// the decoupled method's projective correction needs 8 (CornersReadOptions).
constexpr int kMinCornersHomography = 4;
constexpr int kMinCornersProjective = 8;
// How far (px) a corner may lie outside the imager [-0.5, W-0.5] x [-0.5, H-0.5]
// before the image size is taken to be wrong (detectors stay inside; allow rounding).
constexpr double kImageMarginPx = 2.0;

struct CornersReadOptions {
  int min_views = 3;          // fewer usable images -> InputError
  bool warn_skipped = true;   // "decal: warning: FILE: image X has no detection" on stderr
  cv::Size image_size{0, 0};  // when set, a corner off this imager is an error (--image-size)
  int min_corners_per_view = kMinCornersHomography;  // a view with 1..this-1 corners -> InputError
};

Observations read_corners_vnl(const std::string& path, int width, int height,
                              const CornersReadOptions& options = {});
// Same, from a stream; `name` is used in messages.
Observations parse_corners_vnl(std::istream& in, const std::string& name, int width, int height,
                               const CornersReadOptions& options = {});
// Several corner files read as one set of views, in order (repeated --corners). Refuses the
// same file twice (same path, or the same st_dev/st_ino) and an image name found in two
// files; options.min_views and the limits apply to the total.
Observations read_corners_files(const std::vector<std::string>& paths, int width, int height,
                                const CornersReadOptions& options = {});

// Text of a corners.vnl file (with the legend; full precision, %.17g). Missing points as
// "- - -"; weight w != 1 written as level round(-log2 w). `comment` lines go first as "## ...".
std::string format_corners_vnl(const Observations& obs, const std::string& comment = "");
// format + write_file_atomic
void write_corners_vnl(const std::string& path, const Observations& obs, const std::string& comment = "");

}  // namespace decal

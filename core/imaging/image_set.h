// One camera's calibration images: the files named on the command line (directories
// expanded to the image files in them), their chessboard corners (detect_images) and the
// one image size they share.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/distinct_inputs.h"
#include "core/observations.h"

namespace decal {

// Each entry as given when it is not a directory; a directory becomes its image files
// (extensions jpg jpeg png bmp tif tiff pgm ppm pnm webp, any case; not recursive), sorted
// by name (bytewise), each entry judged alone: one with an image's name that cannot be
// followed (dangling or looping symbolic link, no permission) throws InputError naming it
// (of several, the first by name, so the listing order never matters); one that is no
// regular file (a folder, FIFO or device) is passed over. Throws InputError naming a
// directory without image files.
std::vector<std::string> expand_image_paths(const std::vector<std::string>& paths_or_dirs);

struct ImageSet {
  Observations observations;  // detect_images' result: views named by the paths
  cv::Size size;              // the images' common size
};

// detect_images over `paths`. Throws InputError when there is no path, an image cannot be
// read, an image is given twice (`distinct` as in detect_images), or the images differ in
// size (naming the first that differs from the first image).
ImageSet detect_image_set(const std::vector<std::string>& paths, const Board& board, bool quiet,
                          DistinctFiles* distinct = nullptr);

}  // namespace decal

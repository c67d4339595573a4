// decal detect BOARD IMAGE... -o corners.vnl
#include <sys/stat.h>

#include <iostream>
#include <map>

#include "core/io/corners_io.h"
#include "core/imaging/detect.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal detect --board WxH (--spacing LEN | --object-points FILE [--units U])\n"
    "                    -o corners.vnl [--quiet] IMAGE...\n"
    "\n"
    "Finds the chessboard's W x H inner corners in each image with OpenCV\n"
    "(findChessboardCorners + cornerSubPix, findChessboardCornersSB as fallback) and writes\n"
    "them as mrcal's corners.vnl, row-major in board order, file names as given.\n"
    "Orientation, the same rule in every view: the board's handedness (the camera sees its\n"
    "front), then the square between the first four corners is black (decides 180 degrees\n"
    "when W+H is odd), then the row direction closest to the image's +x axis.\n"
    "An image without the board gets a 'FILE - - -' row and a warning; an image that\n"
    "cannot be read (missing, truncated, not decodable, more than 100 Mpixel) or is given\n"
    "twice is an error (exit 2). --quiet drops the warnings.\n";

// The same image twice (same name, or the same file under two names) would give a
// corners.vnl that every reader refuses: refuse it here, before any detection.
void check_distinct(const std::vector<std::string>& images) {
  if (static_cast<long>(images.size()) > kMaxViews)
    throw InputError("decal detect: " + std::to_string(images.size()) + " images, more than decal's limit of " +
                     std::to_string(kMaxViews));
  std::map<std::string, size_t> names;
  std::map<std::pair<dev_t, ino_t>, size_t> files;
  for (size_t i = 0; i < images.size(); ++i) {
    const auto [n, fresh] = names.emplace(images[i], i);
    if (!fresh) throw InputError(images[i], 0, "image given twice");
    struct stat st {};
    if (::stat(images[i].c_str(), &st) != 0) continue;  // reported when it is read
    const auto [f, new_file] = files.emplace(std::make_pair(st.st_dev, st.st_ino), i);
    if (!new_file) throw InputError(images[i], 0, "is the same file as " + images[f->second] + " (image given twice)");
  }
}

int run(const std::vector<std::string>& argv) {
  auto spec = board_flag_specs();
  spec.push_back({"o"});
  spec.push_back({"quiet", 0});
  const Args a("detect", argv, spec, /*allow_positionals=*/true);
  a.require("o");
  const Board board = board_from_args(a);
  if (a.positionals().empty()) throw InputError("decal detect: no IMAGE given (see 'decal help detect')");
  check_distinct(a.positionals());
  const Observations obs = detect_images(a.positionals(), board, a.has("quiet"));
  write_corners_vnl(a.get("o"), obs,
                    "decal " DECAL_VERSION " detect: " + std::to_string(board.width) + "x" +
                        std::to_string(board.height) + ", " + std::to_string(obs.views.size()) + " of " +
                        std::to_string(a.positionals().size()) + " images with the board");
  return kExitOk;
}

const bool registered = register_command({"detect", "chessboard corners from images -> corners.vnl", kUsage, run});

}  // namespace
}  // namespace decal::tool

// decal detect BOARD IMAGE|DIR... -o corners.vnl
#include <iostream>

#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/imaging/detect.h"
#include "core/imaging/image_set.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal detect --board WxH [--object-points FILE [--units U]]\n"
    "                    -o corners.vnl [--quiet] IMAGE|DIR...\n"
    "       decal detect --board charuco:WxH --spacing LEN --marker LEN [--dictionary NAME]\n"
    "                    -o corners.vnl [--quiet] IMAGE|DIR...\n"
    "\n"
    "Finds the chessboard's W x H inner corners in each image with OpenCV\n"
    "(findChessboardCorners + cornerSubPix, findChessboardCornersSB as fallback) and writes\n"
    "them as mrcal's corners.vnl, row-major in board order, file names as given.\n"
    "Orientation, the same rule in every view: the board's handedness (the camera sees its\n"
    "front), then the square between the first four corners is black (decides 180 degrees\n"
    "when W+H is odd), then the row direction closest to the image's +x axis.\n"
    "A DIR stands for its image files (.jpg .jpeg .png .bmp .tif .tiff .pgm .ppm .pnm .webp,\n"
    "any case, not recursive) sorted by name, as calibrate --images DIR reads it: the same\n"
    "corners.vnl as the files given one by one; an entry that cannot be followed (a dangling\n"
    "or looping symbolic link) is an error naming it (exit 2); folders, FIFOs and devices\n"
    "in it are passed over.\n"
    "An image without the board gets a 'FILE - - -' row and a warning; an image that\n"
    "cannot be read fully (truncated, CRC error, corrupt data the decoder reports) or is\n"
    "given twice (same path, another name of the same file, the same bytes) is an error\n"
    "(exit 2). --quiet drops the warnings.\n"
    "The spacing does not matter here (--spacing is accepted and ignored); --object-points\n"
    "only for boards whose corner layout is mirrored (it decides the handedness).\n"
    "ChArUco (--board charuco:WxH, W x H squares, --spacing the square's side, --marker the\n"
    "marker's, --dictionary OpenCV's name, default DICT_4X4_50): OpenCV's aruco markers, the\n"
    "(W-1) x (H-1) inner corners in OpenCV's corner-id order, sub-pixel refined. Partial views\n"
    "are kept, their missing corners written '- - -'; a view with fewer than 8 corners over 2\n"
    "rows and 2 columns gets a 'FILE - - -' row and a warning.\n";

int run(const std::vector<std::string>& argv) {
  auto spec = board_flag_specs();
  spec.push_back({"o"});
  spec.push_back({"quiet", 0});
  const Args a("detect", argv, spec, /*allow_positionals=*/true);
  a.require("o");
  // Detection needs only the corner counts: a unit spacing stands in for a missing --spacing
  // (a ChArUco board needs its sizes: their ratio places the corners).
  const bool charuco = a.get("board").rfind("charuco:", 0) == 0;
  const bool given = charuco || a.has("spacing") || a.has("object-points") || a.has("units");
  const auto [w, h] = given ? std::make_pair(0, 0) : parse_board_size(a.get("board"));
  const Board board = given ? board_from_args(a) : make_uniform_board(w, h, 1.0, "mm");
  if (a.positionals().empty()) throw InputError("decal detect: no IMAGE given (see 'decal help detect')");
  const std::vector<std::string> images = expand_image_paths(a.positionals());
  if (static_cast<long>(images.size()) > kMaxViews)
    throw InputError("decal detect: " + std::to_string(images.size()) + " images, more than decal's limit of " +
                     std::to_string(kMaxViews));
  OutputTransaction outputs;  // -o is never one of the images
  for (const auto& image : images) outputs.input(image, "IMAGE");
  if (a.has("object-points")) outputs.input(a.get("object-points"), "--object-points");
  outputs.output(a.get("o"), "-o");
  outputs.check();
  // Refuses an image given twice before any detection: a repeated image gives a corners.vnl readers refuse.
  const Observations obs = detect_images(images, board, a.has("quiet"));
  write_corners_vnl(a.get("o"), obs,
                    "decal " DECAL_VERSION " detect: " + std::to_string(board.width) + "x" +
                        std::to_string(board.height) + ", " + std::to_string(obs.views.size()) + " of " +
                        std::to_string(images.size()) + " images with the board");
  outputs.commit();
  return kExitOk;
}

const bool registered = register_command({"detect", "chessboard or ChArUco corners from images -> corners.vnl", kUsage, run});

}  // namespace
}  // namespace decal::tool

// The undistortion maps file of `decal undistort --maps FILE`: new_camera_matrix and the
// cv::remap maps map1, map2 (CV_32FC1, source x and y of each output pixel; -1 where the model
// has no projection). The format follows the file name:
//   .yaml .yml .xml .json   cv::FileStorage text: image_width, image_height, new_camera_matrix,
//                           map1, map2
//   the same + .gz          that text gzip-compressed (cv::FileStorage reads it as it is)
//   .bin                    decal's binary maps, all little-endian (docs/formats.md):
//     offset  size       field
//          0     8       magic "DECALMAP"
//          8     4       uint32 version (1)
//         12     4       uint32 width W
//         16     4       uint32 height H
//         20     4       uint32 offset of map1 (96)
//         24    72       float64[9] new_camera_matrix, row-major
//         96    4 W H    float32 map1, row-major (row v holds u = 0..W-1)
//   96 + 4 W H  4 W H    float32 map2, the same
//     total 96 + 8 W H bytes; a reader checks the magic, the version and the total.
// The gzip stream is zlib's deflate at its fastest level (cv::FileStorage compresses only files it writes itself,
// not the text it gives in memory, and every output goes through core/io/atomic_file.h).
#pragma once
#include <string>

#include <opencv2/core.hpp>

namespace decal {

enum class MapsFormat { Yaml, Xml, Json, Binary };

struct MapsFileFormat {
  MapsFormat format = MapsFormat::Yaml;
  bool gzip = false;  // the text, gzip-compressed
};

// The format from the name (see above); throws InputError "--maps: 'PATH' must end in ...".
MapsFileFormat maps_file_format(const std::string& path);

struct MapsFile {
  cv::Matx33d new_K = cv::Matx33d::eye();
  cv::Mat map1, map2;  // CV_32FC1, H x W
};

// The bytes of the maps file `path` (its format from its name).
std::string format_maps_file(const std::string& path, const MapsFile& maps);

// Reads a .bin maps file; throws InputError naming the file when it is not one (magic,
// version, a size that disagrees with W and H).
MapsFile read_maps_binary(const std::string& path);

}  // namespace decal

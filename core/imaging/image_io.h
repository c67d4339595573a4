// Image file reading and PNG encoding for decal, through the plug-in module
// libdecal_imageio.so (imageio/decal_imageio.cc), loaded with dlopen on first use from the
// directory of libdecal_core.so. This keeps OpenCV's imgcodecs -- and the GDAL stack Debian
// links it with, ~0.08 s CPU per process start -- out of every command that needs no image.
//
// One reader for every command: check_image_file first (missing, not regular, empty,
// truncated, CRC, bit depth, too large), then the decode, during which whatever the codecs
// print (libjpeg's "Corrupt JPEG data: ...", libpng's "libpng error: ...", libtiff's
// warnings, OpenCV's log) is captured, never shown as it is:
//   - the decode failed, or a message tells of damaged data (corrupt, premature end,
//     truncated, CRC, error, invalid, bad, extraneous, unexpected) -> InputError
//     "PATH: corrupt image (the decoder says: FIRST MESSAGE)": the image is refused,
//     --quiet or not;
//   - any other message (e.g. libpng's "iCCP: known incorrect sRGB profile") -> one line
//     "decal: warning: PATH: the decoder says: MESSAGE" on stderr unless `quiet`, and the
//     image is used.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace decal {

// 8-bit grayscale image of the file at `path`. Throws InputError naming the file when it
// cannot be read fully (above), or when the image module cannot be loaded. `content_hash`,
// when given, receives fnv1a64 of the file's bytes.
cv::Mat read_image_gray(const std::string& path, bool quiet = false, unsigned long long* content_hash = nullptr);

// The image at `path` in its own channels and depth, alpha included (a PNG with an alpha
// channel or tRNS, any format OpenCV decodes as 4 channels); the same checks and errors.
cv::Mat read_image(const std::string& path, bool quiet = false);

// Bytes of `img` in the format of the file extension `ext` (".jpg", ".png", ...). Throws
// InputError naming `what` when the format is unknown or encoding fails.
std::vector<unsigned char> encode_image(const cv::Mat& img, const std::string& ext, const std::string& what);

// PNG bytes of an 8-bit 1- or 3-channel image. Throws InputError naming `what` when the
// encoding fails or the module cannot be loaded.
std::vector<unsigned char> encode_png(const cv::Mat& img, const std::string& what);

}  // namespace decal

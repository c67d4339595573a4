// Image file reading and PNG encoding for decal, through the plug-in module
// libdecal_imageio.so (imageio/decal_imageio.cc), loaded with dlopen on first use from the
// directory of libdecal_core.so. This keeps OpenCV's imgcodecs -- and the GDAL stack Debian
// links it with, ~0.08 s CPU per process start -- out of every command that needs no image.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace decal {

// 8-bit grayscale image of the file at `path` (check_image_file first: InputError for a
// missing, truncated or too large file); empty when OpenCV cannot decode it.
// Throws InputError when the image module itself cannot be loaded.
cv::Mat read_image_gray(const std::string& path);

// The image at `path` in its own channels and depth; empty when it cannot be read.
cv::Mat read_image(const std::string& path);

// Bytes of `img` in the format of the file extension `ext` (".jpg", ".png", ...). Throws
// InputError naming `what` when the format is unknown or encoding fails.
std::vector<unsigned char> encode_image(const cv::Mat& img, const std::string& ext, const std::string& what);

// PNG bytes of an 8-bit 1- or 3-channel image. Throws InputError naming `what` when the
// encoding fails or the module cannot be loaded.
std::vector<unsigned char> encode_png(const cv::Mat& img, const std::string& what);

}  // namespace decal

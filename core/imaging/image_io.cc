#include "core/imaging/image_io.h"

#include <cstdlib>
#include <mutex>

#include "core/error.h"
#include "core/imaging/image_check.h"
#include "core/os/plugin.h"

namespace decal {

namespace {

using ReadGray = void (*)(const char*, cv::Mat*);
using EncodePng = bool (*)(const cv::Mat*, std::vector<unsigned char>*);
using ReadAny = void (*)(const char*, cv::Mat*);
using Encode = bool (*)(const char*, const cv::Mat*, std::vector<unsigned char>*);

struct Module {
  ReadGray read_gray = nullptr;
  EncodePng encode_png = nullptr;
  ReadAny read_any = nullptr;
  Encode encode = nullptr;
  std::string error;
};

const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    // OpenCV's own pixel limit, read when imgcodecs is loaded (by this dlopen): formats
    // that check_image_file does not parse are refused by OpenCV before it allocates.
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), 1);
    const std::string file = "libdecal_imageio.so";
    void* h = open_decal_module(file, m.error);
    if (!h) return;
    m.read_gray = reinterpret_cast<ReadGray>(decal_module_symbol(h, file, "decal_imageio_read_gray", m.error));
    m.encode_png = reinterpret_cast<EncodePng>(decal_module_symbol(h, file, "decal_imageio_encode_png", m.error));
    m.read_any = reinterpret_cast<ReadAny>(decal_module_symbol(h, file, "decal_imageio_read_any", m.error));
    m.encode = reinterpret_cast<Encode>(decal_module_symbol(h, file, "decal_imageio_encode", m.error));
  });
  return m;
}

}  // namespace

cv::Mat read_image_gray(const std::string& path) {
  check_image_file(path);
  const Module& m = module();
  if (!m.error.empty()) throw InputError(path, 0, m.error);
  cv::Mat out;
  m.read_gray(path.c_str(), &out);
  return out;
}

cv::Mat read_image(const std::string& path) {
  const Module& m = module();
  if (!m.error.empty()) throw InputError(path, 0, m.error);
  cv::Mat out;
  m.read_any(path.c_str(), &out);
  return out;
}

std::vector<unsigned char> encode_image(const cv::Mat& img, const std::string& ext, const std::string& what) {
  const Module& m = module();
  if (!m.error.empty()) throw InputError(what, 0, m.error);
  std::vector<unsigned char> out;
  if (!m.encode(ext.c_str(), &img, &out)) throw InputError(what, 0, "cannot encode the image as '" + ext + "'");
  return out;
}

std::vector<unsigned char> encode_png(const cv::Mat& img, const std::string& what) {
  const Module& m = module();
  if (!m.error.empty()) throw InputError(what, 0, m.error);
  std::vector<unsigned char> out;
  if (!m.encode_png(&img, &out)) throw InputError(what, 0, "cannot encode PNG");
  return out;
}

}  // namespace decal

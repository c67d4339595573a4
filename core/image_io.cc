#include "core/image_io.h"

#include <dlfcn.h>

#include <mutex>

#include "core/error.h"

namespace decal {

namespace {

using ReadGray = void (*)(const char*, cv::Mat*);
using EncodePng = bool (*)(const cv::Mat*, std::vector<unsigned char>*);

struct Module {
  ReadGray read_gray = nullptr;
  EncodePng encode_png = nullptr;
  std::string error;
};

// The module next to this library (the build tree keeps them together), else wherever the
// dynamic loader finds it.
const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string dir;
    Dl_info info;
    if (dladdr(reinterpret_cast<void*>(&read_image_gray), &info) && info.dli_fname) {
      dir = info.dli_fname;
      const auto slash = dir.rfind('/');
      dir = slash == std::string::npos ? std::string() : dir.substr(0, slash + 1);
    }
    void* h = dlopen((dir + "libdecal_imageio.so").c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) h = dlopen("libdecal_imageio.so", RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = dlerror();
      m.error = std::string("cannot load the image module libdecal_imageio.so: ") + (e ? e : "unknown error");
      return;
    }
    m.read_gray = reinterpret_cast<ReadGray>(dlsym(h, "decal_imageio_read_gray"));
    m.encode_png = reinterpret_cast<EncodePng>(dlsym(h, "decal_imageio_encode_png"));
    if (!m.read_gray || !m.encode_png) m.error = "libdecal_imageio.so lacks its entry points";
  });
  return m;
}

}  // namespace

cv::Mat read_image_gray(const std::string& path) {
  const Module& m = module();
  if (!m.error.empty()) throw InputError(path, 0, m.error);
  cv::Mat out;
  m.read_gray(path.c_str(), &out);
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

#include "core/imaging/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <regex>
#include <sstream>

#include "core/error.h"
#include "core/imaging/image_check.h"
#include "core/os/plugin.h"

#include <opencv2/imgcodecs.hpp>

namespace decal {

namespace {

using Read = void (*)(const char*, int, cv::Mat*, std::string*);
using EncodePng = bool (*)(const cv::Mat*, std::vector<unsigned char>*);
using Encode = bool (*)(const char*, const cv::Mat*, std::vector<unsigned char>*);

struct Module {
  Read read = nullptr;
  EncodePng encode_png = nullptr;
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
    m.read = reinterpret_cast<Read>(decal_module_symbol(h, file, "decal_imageio_read", m.error));
    m.encode_png = reinterpret_cast<EncodePng>(decal_module_symbol(h, file, "decal_imageio_encode_png", m.error));
    m.encode = reinterpret_cast<Encode>(decal_module_symbol(h, file, "decal_imageio_encode", m.error));
  });
  return m;
}

// The lines the codecs printed, trimmed, empty ones dropped, without OpenCV's source
// location ("OpenCV(4.6.0) FILE:LINE: error: (-2:Unspecified error) ", "[ WARN:0@0.01] global
// FILE (LINE) FUNCTION "): what is left is the codec's own words.
std::vector<std::string> message_lines(const std::string& text) {
  static const std::regex location(R"(OpenCV\([^)]*\) \S+:\d+: error: \([^)]*\) |^\[ ?\w+:[^\]]*\] global \S+ \(\d+\) \S+ )");
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = std::regex_replace(line, location, "");
    const size_t b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
    if (b != std::string::npos) lines.push_back(line.substr(b, e - b + 1));
  }
  return lines;
}

// Whether a codec's line tells of data it could not read as written.
bool tells_of_damage(std::string line) {
  std::transform(line.begin(), line.end(), line.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* word : {"corrupt", "premature", "truncat", "crc", "error", "invalid", "bad ", "extraneous",
                           "unexpected", "damaged", "not enough", "too much"})
    if (line.find(word) != std::string::npos) return true;
  return false;
}

// cv::imread flags: the codec's judgement of the file's bytes, turned into decal's lines.
cv::Mat decode(const std::string& path, int flags, bool quiet) {
  const Module& m = module();
  if (!m.error.empty()) throw InputError(path, 0, m.error);
  cv::Mat out;
  std::string printed;
  m.read(path.c_str(), flags, &out, &printed);
  const std::vector<std::string> lines = message_lines(printed);
  const auto damage = std::find_if(lines.begin(), lines.end(), tells_of_damage);
  if (out.empty() || damage != lines.end()) {
    const std::string said = damage != lines.end() ? *damage : lines.empty() ? "" : lines.front();
    throw InputError(path, 0, said.empty() ? "cannot decode the image"
                                           : "corrupt image (the decoder says: " + said.substr(0, 200) + ")");
  }
  if (!quiet)
    for (const std::string& line : lines) std::cerr << "decal: warning: " << path << ": the decoder says: " << line.substr(0, 200) << "\n";
  return out;
}

}  // namespace

cv::Mat read_image_gray(const std::string& path, bool quiet, unsigned long long* content_hash) {
  const ImageFileInfo info = check_image_file(path);
  if (content_hash) *content_hash = info.content_hash;
  return decode(path, cv::IMREAD_GRAYSCALE, quiet);
}

cv::Mat read_image(const std::string& path, bool quiet) {
  const ImageFileInfo info = check_image_file(path);
  constexpr int kOwnChannels = cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH;  // EXIF orientation applied
  if (info.jpeg || (info.png && !info.png_alpha)) return decode(path, kOwnChannels, quiet);
  if (info.png) return decode(path, cv::IMREAD_UNCHANGED, quiet);
  // Another format: only OpenCV knows whether it has alpha.
  cv::Mat unchanged = decode(path, cv::IMREAD_UNCHANGED, quiet);
  return unchanged.channels() == 4 ? unchanged : decode(path, kOwnChannels, true);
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

// Checks of image files before OpenCV decodes them (image_check.h).
#include "core/imaging/image_check.h"

#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>

#include "core/distinct_inputs.h"
#include "core/error.h"

namespace decal {

namespace {

using Bytes = std::vector<unsigned char>;

unsigned be16(const Bytes& b, size_t i) { return (unsigned(b[i]) << 8) | b[i + 1]; }
unsigned long be32(const Bytes& b, size_t i) { return (static_cast<unsigned long>(be16(b, i)) << 16) | be16(b, i + 2); }

struct Header {
  unsigned long width = 0, height = 0;
  bool complete = false;  // the format's end marker was reached inside the file
  std::string problem;    // a structural error found before the end (PNG)
  bool alpha = false;     // PNG: colour type with alpha, or tRNS
};

// CRC-32 of PNG (ISO 3309 polynomial 0xEDB88320, reflected), over a chunk's type and data.
// Written out (ten lines) rather than linking zlib into the core for it.
unsigned long crc32(const unsigned char* p, size_t n) {
  static const auto table = [] {
    std::array<unsigned long, 256> t{};
    for (unsigned long c = 0; c < 256; ++c) {
      unsigned long r = c;
      for (int k = 0; k < 8; ++k) r = (r & 1) ? 0xEDB88320UL ^ (r >> 1) : r >> 1;
      t[c] = r;
    }
    return t;
  }();
  unsigned long c = 0xFFFFFFFFUL;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFUL;
}

// Bit depths PNG allows for each colour type (ISO/IEC 15948, table 11.1).
bool png_depth_allowed(unsigned colour, unsigned depth) {
  switch (colour) {
    case 0: return depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
    case 3: return depth == 1 || depth == 2 || depth == 4 || depth == 8;
    case 2: case 4: case 6: return depth == 8 || depth == 16;
    default: return false;
  }
}

// PNG: signature, IHDR (width, height), then chunks (length, type, data, CRC) up to IEND.
std::optional<Header> png_header(const Bytes& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), sig, 8) != 0) return std::nullopt;
  Header h;
  if (b.size() >= 29 && std::memcmp(&b[12], "IHDR", 4) == 0) {
    h.width = be32(b, 16);
    h.height = be32(b, 20);
    const unsigned depth = b[24], colour = b[25];
    if (!png_depth_allowed(colour, depth))
      h.problem = "corrupt PNG image (bit depth " + std::to_string(depth) + " with colour type " +
                  std::to_string(colour) + ")";
    h.alpha = colour == 4 || colour == 6;
  }
  for (size_t i = 8; i + 8 <= b.size() && h.problem.empty();) {
    const unsigned long length = be32(b, i);
    if (length > b.size() - i - 8 || b.size() - i - 8 - length < 4) break;  // ends inside the chunk: truncated
    const std::string type(reinterpret_cast<const char*>(&b[i + 4]), 4);
    if (crc32(&b[i + 4], 4 + length) != be32(b, i + 8 + length)) {
      h.problem = "corrupt PNG image (CRC error in its " + type + " chunk)";
      break;
    }
    if (type == "tRNS") h.alpha = true;
    if (type == "IEND") {
      h.complete = true;
      break;
    }
    i += 12 + length;
  }
  return h;
}

// JPEG: SOI, segments (length-prefixed) with the frame size in SOFn, entropy-coded data
// after each SOS (0xFF is followed by 0x00 or a restart marker inside it), up to EOI.
std::optional<Header> jpeg_header(const Bytes& b) {
  if (b.size() < 3 || b[0] != 0xFF || b[1] != 0xD8 || b[2] != 0xFF) return std::nullopt;
  Header h;
  size_t i = 2;
  while (i + 1 < b.size()) {
    if (b[i] != 0xFF) {  // entropy-coded data: find the next marker
      ++i;
      continue;
    }
    const unsigned char m = b[i + 1];
    if (m == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (m == 0x00 || (m >= 0xD0 && m <= 0xD7) || m == 0x01) {  // stuffed byte, RSTn, TEM
      i += 2;
      continue;
    }
    if (m == 0xD9) {
      h.complete = true;
      break;
    }
    if (i + 4 > b.size()) break;
    const unsigned length = be16(b, i + 2);
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof && i + 9 <= b.size()) {
      h.height = be16(b, i + 5);
      h.width = be16(b, i + 7);
    }
    i += 2 + length;  // past the segment; after SOS the scan's data follows
  }
  return h;
}

Bytes read_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path, 0, std::string("cannot open image (") + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw InputError(path, 0, "cannot read image: not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot open image (") + std::strerror(errno) + ")");
  Bytes b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, 0, "read error");
  return b;
}

}  // namespace

ImageFileInfo check_image_file(const std::string& path) {
  const Bytes b = read_file(path);
  if (b.empty()) throw InputError(path, 0, "empty image file");
  ImageFileInfo info;
  info.content_hash = fnv1a64(b.data(), b.size());
  auto h = png_header(b);
  const char* format = "PNG";
  info.png = h.has_value();
  if (!h) {
    h = jpeg_header(b);
    format = "JPEG";
    info.jpeg = h.has_value();
  }
  if (!h) return info;  // another format: OpenCV decides (and applies its pixel limit)
  if (h->width == 0 || h->height == 0)
    throw InputError(path, 0, std::string("corrupt ") + format + " image (no image size in its header)");
  const double pixels = static_cast<double>(h->width) * static_cast<double>(h->height);
  if (pixels > static_cast<double>(kMaxImagePixels))
    throw InputError(path, 0, std::string(format) + " image of " + std::to_string(h->width) + "x" +
                                  std::to_string(h->height) + " pixels, more than decal's limit of " +
                                  std::to_string(kMaxImagePixels / 1000000) + " Mpixel");
  if (!h->problem.empty()) throw InputError(path, 0, h->problem);
  if (!h->complete) throw InputError(path, 0, std::string("truncated ") + format + " image (the file ends before its end marker)");
  info.png_alpha = h->alpha;
  return info;
}

}  // namespace decal

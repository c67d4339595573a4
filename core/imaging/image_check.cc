// Checks of image files before OpenCV decodes them (image_check.h).
#include "core/imaging/image_check.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#include "core/error.h"

namespace decal {

namespace {

using Bytes = std::vector<unsigned char>;

unsigned be16(const Bytes& b, size_t i) { return (unsigned(b[i]) << 8) | b[i + 1]; }
unsigned long be32(const Bytes& b, size_t i) { return (static_cast<unsigned long>(be16(b, i)) << 16) | be16(b, i + 2); }

struct Header {
  unsigned long width = 0, height = 0;
  bool complete = false;  // the format's end marker was reached inside the file
};

// PNG: signature, IHDR (width, height), then chunks (length, type, data, CRC) up to IEND.
std::optional<Header> png_header(const Bytes& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), sig, 8) != 0) return std::nullopt;
  Header h;
  if (b.size() >= 24 && std::memcmp(&b[12], "IHDR", 4) == 0) {
    h.width = be32(b, 16);
    h.height = be32(b, 20);
  }
  for (size_t i = 8; i + 8 <= b.size();) {
    const unsigned long length = be32(b, i);
    if (std::memcmp(&b[i + 4], "IEND", 4) == 0) {
      h.complete = true;
      break;
    }
    if (length > b.size()) break;  // a chunk longer than the file: truncated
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

void check_image_file(const std::string& path) {
  const Bytes b = read_file(path);
  if (b.empty()) throw InputError(path, 0, "empty image file");
  auto h = png_header(b);
  const char* format = "PNG";
  if (!h) {
    h = jpeg_header(b);
    format = "JPEG";
  }
  if (!h) return;  // another format: OpenCV decides (and applies its pixel limit)
  if (h->width == 0 || h->height == 0)
    throw InputError(path, 0, std::string("corrupt ") + format + " image (no image size in its header)");
  const double pixels = static_cast<double>(h->width) * static_cast<double>(h->height);
  if (pixels > static_cast<double>(kMaxImagePixels))
    throw InputError(path, 0, std::string(format) + " image of " + std::to_string(h->width) + "x" +
                                  std::to_string(h->height) + " pixels, more than decal's limit of " +
                                  std::to_string(kMaxImagePixels / 1000000) + " Mpixel");
  if (!h->complete) throw InputError(path, 0, std::string("truncated ") + format + " image (the file ends before its end marker)");
}

void check_distinct_images(const std::vector<std::string>& paths) {
  std::map<std::string, size_t> names;
  std::map<std::pair<dev_t, ino_t>, size_t> files;
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!names.emplace(paths[i], i).second) throw InputError(paths[i], 0, "image given twice");
    struct stat st {};
    if (::stat(paths[i].c_str(), &st) != 0) continue;  // reported when it is read
    const auto [f, fresh] = files.emplace(std::make_pair(st.st_dev, st.st_ino), i);
    if (!fresh) throw InputError(paths[i], 0, "is the same file as " + paths[f->second] + " (image given twice)");
  }
}

}  // namespace decal

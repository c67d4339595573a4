#include "core/io/maps_io.h"

#include <cstdint>
#include <algorithm>
#include <cstring>

#include <zlib.h>

#include "core/error.h"
#include "core/io/read_file.h"

namespace decal {

namespace {

constexpr char kMagic[8] = {'D', 'E', 'C', 'A', 'L', 'M', 'A', 'P'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kHeaderBytes = 96;

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool host_little_endian() {
  const uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// n little-endian bytes of the value's object representation
void put_le(std::string& out, const void* value, size_t n) {
  const auto* b = static_cast<const unsigned char*>(value);
  for (size_t i = 0; i < n; ++i) out.push_back(static_cast<char>(b[host_little_endian() ? i : n - 1 - i]));
}

void get_le(const std::string& in, size_t at, void* value, size_t n) {
  auto* b = static_cast<unsigned char*>(value);
  for (size_t i = 0; i < n; ++i) b[host_little_endian() ? i : n - 1 - i] = static_cast<unsigned char>(in[at + i]);
}

void put_floats(std::string& out, const cv::Mat& m) {
  const size_t at = out.size(), n = m.total();
  out.resize(at + 4 * n);
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  std::memcpy(&out[at], c.ptr<float>(), 4 * n);
  if (!host_little_endian())
    for (size_t i = 0; i < n; ++i) std::reverse(&out[at + 4 * i], &out[at + 4 * i + 4]);
}

cv::Mat get_floats(const std::string& in, size_t at, int rows, int cols) {
  cv::Mat m(rows, cols, CV_32FC1);
  std::memcpy(m.ptr<float>(), &in[at], 4 * m.total());
  if (!host_little_endian()) {
    auto* b = reinterpret_cast<unsigned char*>(m.ptr<float>());
    for (size_t i = 0; i < m.total(); ++i) std::reverse(b + 4 * i, b + 4 * i + 4);
  }
  return m;
}

std::string binary_maps(const MapsFile& maps) {
  std::string out;
  out.reserve(kHeaderBytes + 8 * maps.map1.total());
  out.append(kMagic, 8);
  const uint32_t header[4] = {kVersion, static_cast<uint32_t>(maps.map1.cols), static_cast<uint32_t>(maps.map1.rows),
                              kHeaderBytes};
  for (uint32_t v : header) put_le(out, &v, 4);
  for (int i = 0; i < 9; ++i) put_le(out, &maps.new_K.val[i], 8);
  put_floats(out, maps.map1);
  put_floats(out, maps.map2);
  return out;
}

std::string storage_text(const MapsFile& maps, MapsFormat format) {
  const int flag = format == MapsFormat::Xml    ? cv::FileStorage::FORMAT_XML
                   : format == MapsFormat::Json ? cv::FileStorage::FORMAT_JSON
                                                : cv::FileStorage::FORMAT_YAML;
  cv::FileStorage out(".", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | flag);
  out << "image_width" << maps.map1.cols << "image_height" << maps.map1.rows;
  out << "new_camera_matrix" << cv::Mat(maps.new_K);
  out << "map1" << maps.map1 << "map2" << maps.map2;
  return out.releaseAndGetString();
}

// A gzip stream (RFC 1952) of `text` at zlib's fastest level: on maps text it compresses 3.6x
// faster than the default level for a file 13 % larger (bench/maps_format.md).
std::string gzip(const std::string& text, const std::string& path) {
  z_stream z{};
  if (deflateInit2(&z, Z_BEST_SPEED, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw InputError(path, 0, "cannot start gzip compression");
  std::string out(deflateBound(&z, text.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.next_out = reinterpret_cast<Bytef*>(&out[0]);
  // deflate's counts are 32-bit: feed and drain at most 1 GiB at a time
  const size_t chunk = size_t(1) << 30;
  size_t in_left = text.size();
  int rc = Z_OK;
  while (rc == Z_OK) {
    if (z.avail_in == 0 && in_left > 0) {
      z.avail_in = static_cast<uInt>(std::min(in_left, chunk));
      in_left -= z.avail_in;
    }
    z.avail_out = static_cast<uInt>(std::min(out.size() - z.total_out, chunk));
    rc = deflate(&z, in_left == 0 ? Z_FINISH : Z_NO_FLUSH);
  }
  const size_t n = z.total_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw InputError(path, 0, "gzip compression failed");
  out.resize(n);
  return out;
}

}  // namespace

MapsFileFormat maps_file_format(const std::string& path) {
  MapsFileFormat f;
  std::string name = path;
  if (ends_with(name, ".gz")) {
    f.gzip = true;
    name.resize(name.size() - 3);
  }
  if (!f.gzip && ends_with(name, ".bin")) {
    f.format = MapsFormat::Binary;
    return f;
  }
  if (ends_with(name, ".yaml") || ends_with(name, ".yml")) f.format = MapsFormat::Yaml;
  else if (ends_with(name, ".xml")) f.format = MapsFormat::Xml;
  else if (ends_with(name, ".json")) f.format = MapsFormat::Json;
  else
    throw InputError("--maps: '" + path + "' must end in .yaml, .yml, .xml or .json (each optionally + .gz) or .bin");
  return f;
}

std::string format_maps_file(const std::string& path, const MapsFile& maps) {
  const MapsFileFormat f = maps_file_format(path);
  if (f.format == MapsFormat::Binary) return binary_maps(maps);
  std::string text = storage_text(maps, f.format);
  return f.gzip ? gzip(text, path) : text;
}

MapsFile read_maps_binary(const std::string& path) {
  const std::string in = read_whole_file_or_throw(path);
  if (in.size() < kHeaderBytes || std::memcmp(in.data(), kMagic, 8) != 0)
    throw InputError(path, 0, "not a decal binary maps file (no DECALMAP header)");
  uint32_t header[4];
  for (int i = 0; i < 4; ++i) get_le(in, 8 + 4 * i, &header[i], 4);
  if (header[0] != kVersion) throw InputError(path, 0, "binary maps version " + std::to_string(header[0]) + ", expected 1");
  const uint64_t w = header[1], h = header[2];
  if (header[3] != kHeaderBytes || w == 0 || h == 0 || w > 1u << 20 || h > 1u << 20 ||
      in.size() != kHeaderBytes + 8 * w * h)
    throw InputError(path, 0, "binary maps of " + std::to_string(w) + "x" + std::to_string(h) + " must be " +
                                  std::to_string(kHeaderBytes + 8 * w * h) + " bytes, the file has " +
                                  std::to_string(in.size()));
  MapsFile m;
  for (int i = 0; i < 9; ++i) get_le(in, 24 + 8 * i, &m.new_K.val[i], 8);
  m.map1 = get_floats(in, kHeaderBytes, static_cast<int>(h), static_cast<int>(w));
  m.map2 = get_floats(in, kHeaderBytes + 4 * w * h, static_cast<int>(h), static_cast<int>(w));
  return m;
}

}  // namespace decal

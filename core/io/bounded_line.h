// std::getline without the unbounded line: a line longer than `max_bytes` is an InputError
// ("NAME:LINE: line longer than N bytes") before it is held in memory, so a hostile input
// cannot make a reader take gigabytes for one line.
#pragma once
#include <istream>
#include <string>
#include <vector>

#include "core/error.h"

namespace decal {

// The line limit of decal's text inputs (corners, object points, map's stdin): docs/formats.md, "Limits".
constexpr size_t kMaxLineBytes = 8192;

// Next line of `in` into `text` (without the '\n'); false at the end of the stream.
// `buf` is scratch space kept by the caller between calls; `lineno` is the line's number.
inline bool read_bounded_line(std::istream& in, std::vector<char>& buf, std::string& text, size_t max_bytes,
                              const std::string& name, long lineno) {
  buf.resize(max_bytes + 1);  // max_bytes characters and the terminating NUL
  in.getline(buf.data(), static_cast<std::streamsize>(buf.size()));
  const std::streamsize got = in.gcount();
  if (in.bad()) throw InputError(name, lineno, "read error");
  if (in.fail() && !in.eof())  // the buffer filled before a '\n'
    throw InputError(name, lineno, "line longer than " + std::to_string(max_bytes) + " bytes (decal's limit)");
  if (got == 0 && in.eof()) return false;
  if (in.eof()) {  // a last line without '\n'
    text.assign(buf.data(), static_cast<size_t>(got));
    in.clear(in.rdstate() & ~std::ios::failbit);
    return true;
  }
  text.assign(buf.data(), static_cast<size_t>(got - 1));  // gcount counts the '\n'
  return true;
}

}  // namespace decal

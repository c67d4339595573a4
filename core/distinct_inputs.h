// The same view given twice, refused wherever views come from: a view counted twice weighs
// double in the least squares and shrinks the projection uncertainty by sqrt(2), so a
// quality gate would pass a camera it should stop.
//
// Files are the same when their names are equal, or when stat() gives one (st_dev, st_ino):
// another spelling of the path, a hard link or a symbolic link. Images are also the same
// when their bytes are (FNV-1a 64 of the bytes, confirmed byte by byte on a match, so a hash
// collision never refuses two different images). Corner views are the same when every
// corner's position and weight are equal.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

#include "core/observations.h"

namespace decal {

// FNV-1a, 64 bits, of n bytes (a content fingerprint, not a cryptographic hash).
unsigned long long fnv1a64(const unsigned char* data, size_t n);

class DistinctFiles {
 public:
  // `kind` names the files in messages: "image", "corner file".
  explicit DistinctFiles(std::string kind) : kind_(std::move(kind)) {}

  // Throws InputError "PATH: KIND given twice" for a name seen before, "PATH: is the same
  // file as EARLIER (KIND given twice)" for a file seen before under another name. A path
  // stat() cannot reach is left to its reader.
  void add(const std::string& path);

  // Throws InputError "PATH: has the same content as EARLIER (KIND given twice)" when a file
  // added with its content before has the same bytes (`hash` is fnv1a64 of them).
  void add_content(const std::string& path, unsigned long long hash);

 private:
  std::string kind_;
  std::map<std::string, std::string> names_;  // path as given -> itself
  std::map<std::pair<dev_t, ino_t>, std::string> files_;
  std::multimap<unsigned long long, std::string> contents_;
};

// The first view (index `later`) whose corners repeat an earlier view's (`earlier`), or
// nullopt. Only views with at least one corner present are compared.
struct RepeatedView {
  size_t earlier, later;
};
std::optional<RepeatedView> first_repeated_view(const Observations& obs);

}  // namespace decal

// The same view given twice (distinct_inputs.h). FNV-1a is written out here: eight lines,
// where a library hash would add a dependency to the core for a fingerprint that is checked
// byte by byte anyway.
#include "core/distinct_inputs.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <unordered_map>

#include "core/error.h"

namespace decal {

namespace {

bool same_bytes(const std::string& a, const std::string& b) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  if (!fa || !fb) return false;
  return std::equal(std::istreambuf_iterator<char>(fa), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(fb), std::istreambuf_iterator<char>());
}

// Fingerprint of a view's corners: the weights and the present corners' coordinates.
unsigned long long view_hash(const View& v) {
  std::vector<double> values;
  values.reserve(3 * v.weights.size());
  for (size_t i = 0; i < v.weights.size(); ++i) {
    values.push_back(v.weights[i]);
    if (v.weights[i] > 0) {
      values.push_back(v.points[i].x);
      values.push_back(v.points[i].y);
    }
  }
  return fnv1a64(reinterpret_cast<const unsigned char*>(values.data()), values.size() * sizeof(double));
}

bool same_corners(const View& a, const View& b) {
  if (a.weights != b.weights) return false;
  for (size_t i = 0; i < a.weights.size(); ++i)
    if (a.weights[i] > 0 && a.points[i] != b.points[i]) return false;
  return true;
}

}  // namespace

unsigned long long fnv1a64(const unsigned char* data, size_t n) {
  unsigned long long h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

void DistinctFiles::add(const std::string& path) {
  if (!names_.emplace(path, path).second) throw InputError(path, 0, kind_ + " given twice");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  const auto [it, fresh] = files_.emplace(std::make_pair(st.st_dev, st.st_ino), path);
  if (!fresh) throw InputError(path, 0, "is the same file as " + it->second + " (" + kind_ + " given twice)");
}

void DistinctFiles::add_content(const std::string& path, unsigned long long hash) {
  const auto range = contents_.equal_range(hash);
  for (auto it = range.first; it != range.second; ++it)
    if (same_bytes(it->second, path))
      throw InputError(path, 0, "has the same content as " + it->second + " (" + kind_ + " given twice)");
  contents_.emplace(hash, path);
}

std::optional<RepeatedView> first_repeated_view(const Observations& obs) {
  std::unordered_multimap<unsigned long long, size_t> seen;
  for (size_t i = 0; i < obs.views.size(); ++i) {
    const View& v = obs.views[i];
    if (v.count_present() == 0) continue;
    const unsigned long long h = view_hash(v);
    const auto range = seen.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (same_corners(obs.views[it->second], v)) return RepeatedView{it->second, i};
    seen.emplace(h, i);
  }
  return std::nullopt;
}

}  // namespace decal

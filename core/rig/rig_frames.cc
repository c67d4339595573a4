#include "core/rig/rig_frames.h"

#include <algorithm>
#include <cctype>
#include <fnmatch.h>
#include <map>

#include "core/error.h"

namespace decal {

namespace {

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Common prefix and suffix of the names, neither reaching into a run of digits.
void common_affixes(const std::vector<std::string>& names, size_t& prefix, size_t& suffix) {
  prefix = names[0].size();
  suffix = names[0].size();
  for (const auto& n : names) {
    size_t p = 0;
    while (p < prefix && p < n.size() && n[p] == names[0][p]) ++p;
    prefix = p;
    size_t s = 0;
    while (s < suffix && s < n.size() && n[n.size() - 1 - s] == names[0][names[0].size() - 1 - s]) ++s;
    suffix = s;
  }
  const std::string& n0 = names[0];
  while (prefix > 0 && is_digit(n0[prefix - 1])) --prefix;
  while (suffix > 0 && is_digit(n0[n0.size() - suffix])) --suffix;
  if (names.size() == 1) {
    // One image: its number is its last run of digits.
    const size_t last = n0.find_last_of("0123456789");
    if (last == std::string::npos) return;
    size_t first = last;
    while (first > 0 && is_digit(n0[first - 1])) --first;
    prefix = first;
    suffix = n0.size() - 1 - last;
  }
}

}  // namespace

int RigViews::view_at(int c, int f) const {
  const auto& fov = frame_of_view[c];
  for (size_t v = 0; v < fov.size(); ++v)
    if (fov[v] == f) return static_cast<int>(v);
  return -1;
}

std::vector<int> RigViews::frames_of(int c) const {
  std::vector<int> f = frame_of_view[c];
  std::sort(f.begin(), f.end());
  return f;
}

std::vector<Observations> split_by_globs(const Observations& all, const std::vector<std::string>& globs) {
  std::vector<Observations> cams(globs.size());
  std::vector<int> owner(all.views.size(), -1);
  for (size_t c = 0; c < globs.size(); ++c) {
    cams[c].width = all.width;
    cams[c].height = all.height;
    for (size_t v = 0; v < all.views.size(); ++v) {
      if (fnmatch(globs[c].c_str(), all.views[v].name.c_str(), 0) != 0) continue;
      if (owner[v] >= 0)
        throw InputError("--camera " + quote_input(globs[c]) + ": image '" + all.views[v].name +
                         "' is matched by --camera " + quote_input(globs[owner[v]]) + " too");
      owner[v] = static_cast<int>(c);
      cams[c].views.push_back(all.views[v]);
    }
    for (const auto& s : all.skipped)
      if (fnmatch(globs[c].c_str(), s.c_str(), 0) == 0) cams[c].skipped.push_back(s);
    if (cams[c].views.empty())
      throw InputError("--camera " + quote_input(globs[c]) + ": matches no image with corners in the corner files");
  }
  return cams;
}

RigViews assign_frames(const std::vector<std::string>& camera_names, const std::vector<Observations>& cameras) {
  RigViews rv;
  rv.camera_names = camera_names;
  rv.cameras = cameras;
  std::vector<std::vector<long>> numbers(cameras.size());
  std::map<long, int> seen_by;  // frame number -> cameras seeing it
  for (size_t c = 0; c < cameras.size(); ++c) {
    std::vector<std::string> names;
    for (const auto& v : cameras[c].views) names.push_back(base_name(v.name));
    size_t prefix = 0, suffix = 0;
    common_affixes(names, prefix, suffix);
    std::map<long, std::string> mine;
    for (const auto& n : names) {
      const std::string mid = prefix + suffix <= n.size() ? n.substr(prefix, n.size() - prefix - suffix) : "";
      if (mid.empty() || mid.size() > 9 || !std::all_of(mid.begin(), mid.end(), is_digit))
        throw InputError("camera " + camera_names[c] + ": image '" + n + "' has no frame number between '" +
                         n.substr(0, prefix) + "' and '" + n.substr(n.size() - std::min(suffix, n.size())) +
                         "' (names must be PREFIX NUMBER SUFFIX, as mrcal pairs them)");
      const long num = std::stol(mid);
      if (mine.count(num))
        throw InputError("camera " + camera_names[c] + ": images '" + mine[num] + "' and '" + n + "' have the same frame number " +
                         std::to_string(num));
      mine[num] = n;
      numbers[c].push_back(num);
      ++seen_by[num];
    }
  }
  bool shared = false;
  for (const auto& [num, count] : seen_by) {
    rv.frame_ids.push_back(std::to_string(num));
    shared |= count > 1;
  }
  if (!shared && cameras.size() > 1)
    throw InputError("the frame numbers pair no images: no frame number is seen by two cameras (" + camera_names[0] +
                     ": " + cameras[0].views.front().name + " ..., " + camera_names[1] + ": " +
                     cameras[1].views.front().name + " ...)");
  rv.frame_of_view.resize(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c)
    for (long num : numbers[c])
      rv.frame_of_view[c].push_back(static_cast<int>(std::distance(seen_by.begin(), seen_by.find(num))));
  return rv;
}

RigViews select_frames(const RigViews& rv, const std::vector<int>& keep) {
  RigViews out;
  out.camera_names = rv.camera_names;
  std::vector<int> new_index(rv.frame_ids.size(), -1);
  for (size_t k = 0; k < keep.size(); ++k) {
    new_index[keep[k]] = static_cast<int>(k);
    out.frame_ids.push_back(rv.frame_ids[keep[k]]);
  }
  out.cameras.resize(rv.cameras.size());
  out.frame_of_view.resize(rv.cameras.size());
  for (size_t c = 0; c < rv.cameras.size(); ++c) {
    out.cameras[c].width = rv.cameras[c].width;
    out.cameras[c].height = rv.cameras[c].height;
    for (size_t v = 0; v < rv.cameras[c].views.size(); ++v) {
      const int f = new_index[rv.frame_of_view[c][v]];
      if (f < 0) continue;
      out.cameras[c].views.push_back(rv.cameras[c].views[v]);
      out.frame_of_view[c].push_back(f);
    }
  }
  return out;
}

}  // namespace decal

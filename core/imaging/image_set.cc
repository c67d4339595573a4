#include "core/imaging/image_set.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.h"
#include "core/imaging/detect.h"

namespace decal {

namespace {

namespace fs = std::filesystem;

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".pnm", ".webp"})
    if (ext == e) return true;
  return false;
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

std::vector<std::string> expand_image_paths(const std::vector<std::string>& paths_or_dirs) {
  std::vector<std::string> out;
  for (const std::string& p : paths_or_dirs) {
    std::error_code ec;
    if (!fs::is_directory(p, ec)) {
      out.push_back(p);
      continue;
    }
    // Each entry judged alone, and the outcome made independent of the listing order: the
    // names are sorted, and of several bad entries the first by name is reported.
    std::vector<std::string> files;
    std::vector<std::pair<std::string, std::string>> bad;  // entry, why it cannot be followed
    fs::directory_iterator it(p, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      const fs::path entry = it->path();
      if (!is_image_file(entry)) continue;
      std::error_code sec, lec;
      const fs::file_status st = fs::status(entry, sec);
      if (sec || !fs::exists(st)) {
        const bool link = fs::is_symlink(fs::symlink_status(entry, lec));
        std::string why = "cannot be read (" + sec.message() + ")";
        if (link && st.type() == fs::file_type::not_found) why = "is a dangling symbolic link (its target does not exist)";
        else if (link) why = "is a symbolic link that cannot be followed (" + sec.message() + ")";
        bad.emplace_back(entry.string(), why);
        continue;
      }
      if (fs::is_regular_file(st)) files.push_back(entry.string());
    }
    if (ec) throw InputError(p, 0, "cannot list the directory: " + ec.message());
    if (!bad.empty()) {
      std::sort(bad.begin(), bad.end());
      throw InputError(bad.front().first, 0, bad.front().second + ", in the image folder " + p);
    }
    if (files.empty()) throw InputError(p, 0, "directory holds no image files (.jpg .png .bmp .tif .pgm ...)");
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

ImageSet detect_image_set(const std::vector<std::string>& paths, const Board& board, bool quiet,
                          DistinctFiles* distinct) {
  if (paths.empty()) throw InputError("no image given");
  ImageSet set;
  std::vector<cv::Size> sizes;
  set.observations = detect_images(paths, board, quiet, &sizes, distinct);
  set.size = sizes.front();
  for (size_t i = 1; i < sizes.size(); ++i)
    if (sizes[i] != set.size)
      throw InputError(paths[i], 0, "image is " + size_text(sizes[i]) + " but " + paths.front() + " is " +
                                        size_text(set.size) + ": one camera's images must share one size");
  return set;
}

}  // namespace decal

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
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(p, ec))
      if (entry.is_regular_file(ec) && is_image_file(entry.path())) files.push_back(entry.path().string());
    if (ec) throw InputError(p, 0, "cannot list the directory: " + ec.message());
    if (files.empty()) throw InputError(p, 0, "directory holds no image files (.jpg .png .bmp .tif .pgm ...)");
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

ImageSet detect_image_set(const std::vector<std::string>& paths, const Board& board, bool quiet) {
  if (paths.empty()) throw InputError("no image given");
  for (size_t i = 1; i < paths.size(); ++i)
    if (std::find(paths.begin(), paths.begin() + i, paths[i]) != paths.begin() + i)
      throw InputError(paths[i], 0, "image given twice");
  ImageSet set;
  std::vector<cv::Size> sizes;
  set.observations = detect_images(paths, board, quiet, &sizes);
  set.size = sizes.front();
  for (size_t i = 1; i < sizes.size(); ++i)
    if (sizes[i] != set.size)
      throw InputError(paths[i], 0, "image is " + size_text(sizes[i]) + " but " + paths.front() + " is " +
                                        size_text(set.size) + ": one camera's images must share one size");
  return set;
}

}  // namespace decal

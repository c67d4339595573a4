#include "core/io/output_plan.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

#include "core/error.h"

namespace decal {
namespace {

namespace fs = std::filesystem;

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string lexical(const std::string& dir) {
  std::string s = fs::path(dir).lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s.empty() ? "." : s;
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

std::string errno_text() { return std::strerror(errno); }

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InputError(path, 0, what); }

// A folder that may not exist yet: its nearest existing ancestor is a writable directory.
void check_creatable(const std::string& dir, const std::string& path, const std::string& who) {
  fs::path p = fs::path(dir).lexically_normal();
  struct stat st {};
  while (::stat(p.c_str(), &st) != 0) {
    if ((errno != ENOENT && errno != ENOTDIR) || p == "." || p == "/")
      fail(path, who + "cannot create folder " + dir + ": " + errno_text());
    p = p.has_parent_path() ? p.parent_path() : fs::path(".");
  }
  if (!S_ISDIR(st.st_mode)) fail(path, who + "cannot create folder " + dir + ": " + p.string() + " is not a directory");
  if (::access(p.c_str(), W_OK | X_OK) != 0) fail(path, who + "cannot create folder " + dir + ": " + errno_text());
}

}  // namespace

std::string output_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  std::error_code absolute_error, canonical_error;
  const fs::path absolute = fs::absolute(path, absolute_error);
  if (absolute_error) return "";
  const fs::path canonical = fs::weakly_canonical(absolute, canonical_error);
  return canonical_error ? std::string() : "path " + canonical.string();
}

void OutputPlan::input(const std::string& path, const std::string& flag) { inputs_.push_back({path, flag}); }

void OutputPlan::output(const std::string& path, const std::string& flag) { outputs_.push_back({path, flag}); }

void OutputPlan::folder(const std::string& dir, const std::string& flag) { folders_.push_back({dir, flag}); }

std::string OutputPlan::flag_of(const std::string& path) const {
  for (const Declared& d : outputs_)
    if (d.path == path) return d.flag;
  return "";
}

bool OutputPlan::in_planned_folder(const std::string& path) const {
  const std::string folder = lexical(folder_of(path));
  for (const Declared& f : folders_) {  // the folder or one of its parents, created with it
    const std::string planned = lexical(f.path);
    if (planned == folder || planned.rfind(folder == "/" ? folder : folder + "/", 0) == 0) return true;
  }
  return false;
}

// Messages: "PATH: FLAG: problem" ("PATH: problem" for an undeclared output).
void OutputPlan::check_output(const std::string& path, const std::string& flag) const {
  const std::string who = flag.empty() ? "" : flag + ": ";
  if (path.empty()) throw InputError(who + "empty file name");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) fail(path, who + "refusing to replace " + kind_of(st.st_mode) + " (not a regular file)");
    for (const Declared& in : inputs_) {
      struct stat is {};
      if (::stat(in.path.c_str(), &is) == 0 && is.st_dev == st.st_dev && is.st_ino == st.st_ino)
        fail(path, who + "refusing to overwrite the input " + in.flag + " " + in.path);
    }
  } else if (errno != ENOENT && !(errno == ENOTDIR && in_planned_folder(path))) {
    fail(path, who + "cannot write: " + errno_text());
  }
  const std::string folder = folder_of(path);
  if (::stat(folder.c_str(), &st) != 0) {
    if ((errno == ENOENT || errno == ENOTDIR) && in_planned_folder(path)) return check_creatable(folder, path, who);
    fail(path, who + "cannot write: folder " + folder + ": " + errno_text());
  }
  if (!S_ISDIR(st.st_mode)) fail(path, who + "cannot write: " + folder + " is not a directory");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    fail(path, who + "cannot write in folder " + folder + ": " + errno_text());
}

void OutputPlan::check() const {
  for (const Declared& f : folders_) {
    struct stat st {};
    if (::stat(f.path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
      fail(f.path, (f.flag.empty() ? "" : f.flag + ": ") + "not a directory");
  }
  std::vector<std::string> ids;
  for (const Declared& out : outputs_) {
    check_output(out.path, out.flag);
    ids.push_back(output_identity(out.path));
    for (size_t j = 0; j + 1 < ids.size(); ++j)
      if (!ids.back().empty() && ids[j] == ids.back())
        fail(out.path, (out.flag.empty() ? "" : out.flag + ": ") + "the same file as " +
                           (outputs_[j].flag.empty() ? "" : outputs_[j].flag + " ") + outputs_[j].path);
  }
}

}  // namespace decal

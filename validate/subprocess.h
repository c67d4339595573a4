// Runs an external program (mrcal's Python tools) without a shell: fork + execv, its
// stdout and stderr captured to files in `workdir`, which is also its working directory.
#pragma once
#include <string>
#include <vector>

namespace decal::validate {

struct ProcessResult {
  int exit_code = -1;       // -1 when it could not start or was killed by a signal
  std::string out, err;     // captured stdout, stderr
};

// argv[0] is the program path. Throws InputError when the program cannot be started.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& workdir);

// A temporary directory (under $TMPDIR or /tmp), removed with its files on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "decal-validate");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The last non-empty line of a text (for one-line error messages).
std::string last_line(const std::string& text);

}  // namespace decal::validate

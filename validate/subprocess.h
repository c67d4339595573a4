// Runs an external program (mrcal's Python tools) without a shell: fork + execv, its
// stdout and stderr captured to files in `workdir`, which is also its working directory.
// The program leads its own process group, which a timeout or a termination signal of
// decal stops as a whole, and it gets SIGTERM when decal dies (PR_SET_PDEATHSIG).
#pragma once
#include <signal.h>

#include <string>
#include <vector>

namespace decal::validate {

struct ProcessResult {
  int exit_code = -1;       // -1 when it could not start or was killed by a signal
  std::string out, err;     // captured stdout, stderr
};

// argv[0] is the program path. Throws InputError when the program cannot be started, or when
// it runs longer than `timeout_seconds` (> 0; then its process group gets SIGTERM, SIGKILL 2 s
// later). A SIGTERM, SIGINT or SIGHUP of decal meanwhile stops the program the same way and
// is then re-raised: it takes effect when the last TempDir has removed its directory.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& workdir,
                          double timeout_seconds = 0);

// A temporary directory (under $TMPDIR or /tmp), removed with its files on destruction.
// While one exists, SIGTERM, SIGINT and SIGHUP are held pending (run_process handles them),
// so that the directory is removed before such a signal ends the process.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "decal-validate");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  sigset_t previous_mask_;
  std::string path_;
};

// The last non-empty line of a text (for one-line error messages).
std::string last_line(const std::string& text);

}  // namespace decal::validate

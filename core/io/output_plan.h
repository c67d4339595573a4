// The output plan of a command: every file it will write, each with the flag that names it,
// and every file it must never replace, all checked before the command's work starts.
//
// An output is refused when
//   - it is the same file as a declared input: for an existing output, the same st_dev and
//     st_ino after symlinks (so another spelling, "..", a symlink or a hard link counts);
//   - it is the same file as another output: the same st_dev/st_ino when it exists, else
//     the same canonical folder (symlinks resolved) and name;
//   - after symlinks it exists and is not a regular file (a FIFO, device, directory or
//     socket is never replaced);
//   - its folder does not exist, is not a directory or is not writable. A folder declared
//     with folder() (or a parent of one) may be missing (the command creates it once the
//     plan holds): then its nearest existing ancestor must be a writable directory.
// Each refusal is an InputError "PATH: FLAG: problem" (exit 2). Inputs that cannot be
// stat-ed are skipped here (their readers report them).
#pragma once
#include <string>
#include <vector>

namespace decal {

class OutputPlan {
 public:
  void input(const std::string& path, const std::string& flag);
  void output(const std::string& path, const std::string& flag);
  // `dir` is created by the command after check(): outputs inside it or in one of its
  // parents need not find their folder yet.
  void folder(const std::string& dir, const std::string& flag);

  // Checks every declared output; throws InputError for the first refused one.
  void check() const;
  // Checks one output (declared or not) against the inputs, its kind and its folder.
  void check_output(const std::string& path, const std::string& flag) const;
  // The flag `path` was declared with as an output ("" when none or not declared).
  std::string flag_of(const std::string& path) const;

 private:
  struct Declared {
    std::string path, flag;
  };
  bool in_planned_folder(const std::string& path) const;

  std::vector<Declared> inputs_, outputs_, folders_;
};

// The identity of an output path: "dev:ino" of the existing file, else the canonical folder
// and name ("" when the folder cannot be resolved). Two outputs are the same file when
// their identities are equal and not empty.
std::string output_identity(const std::string& path);

}  // namespace decal

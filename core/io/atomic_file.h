// Output files that never destroy anything and are never seen half-written.
//
// Each output is written to a temp file created exclusively (mkstemp: O_CREAT|O_EXCL, a
// random name, so a planted file or symlink is never followed) in the output's own folder,
// under a short name (".decal-XXXXXX", so that a legal 255-byte output name still works),
// flushed to disk, and renamed onto its name only when complete. Its permissions are
// those of a new file under the umask.
//
// Every output is checked before it is written, by the rules of the output plan
// (core/io/output_plan.h): never onto an input or another output, never onto a special
// file, in a writable folder.
//
// OutputTransaction: a command declares its inputs and outputs up front (its OutputPlan)
// and check()s them all before its work; while the transaction is open, write_file_atomic()
// stages into it, and commit() renames every staged file into place only when all of them
// are complete (all or nothing). Temp files are removed when the transaction ends without
// commit (an exception) and when the process gets SIGTERM, SIGINT or SIGHUP (an
// async-signal-safe handler, then the signal's previous action).
#pragma once
#include <string>
#include <sys/types.h>
#include <vector>

#include "core/io/output_plan.h"

namespace decal {

// Writes `content` as `path` (staged into the open OutputTransaction, if any). Throws
// InputError naming `path` when it is refused or cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

// Writes `text` to stdout and flushes it. Throws InputError "stdout: cannot write: ..."
// on a write error (a full disk, a closed pipe with SIGPIPE ignored).
void write_stdout(const std::string& text);

class OutputTransaction {
 public:
  OutputTransaction();   // at most one is open at a time
  ~OutputTransaction();  // removes the temp files unless committed
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  // The open transaction, or nullptr.
  static OutputTransaction* current();

  // `flag` names the path in messages ("--corners", "-o"). An input that cannot be
  // stat-ed is ignored here (its reader reports it).
  void input(const std::string& path, const std::string& flag);
  void output(const std::string& path, const std::string& flag);
  // A folder the command creates after check() (OutputPlan::folder).
  void folder(const std::string& dir, const std::string& flag);
  // Checks every declared output (OutputPlan::check); throws InputError for the first refused one.
  void check() const;

  // Writes `content` to a new temp file for `path` (checked first, declared or not).
  void stage(const std::string& path, const std::string& content);
  // `path` is removed at commit (a stale file that must not survive next to the new ones).
  void remove_on_commit(const std::string& path);
  // Re-checks, then renames every staged file into place and removes the remove_on_commit
  // paths, and closes the transaction. Throws InputError when a check or a rename fails (a
  // rename fails only if the folder changed under the run; the files renamed stay).
  void commit();

 private:
  struct Staged {
    std::string path;
    int slot;  // the temp's slot in the signal handler's table
  };
  void discard();

  OutputPlan plan_;
  std::vector<Staged> staged_;
  std::vector<std::string> removals_;
};

}  // namespace decal

// Runs child processes, at most `jobs` at a time, for "decal batch". Each child is a fork +
// exec with its stdout and stderr captured to a log file, so one child's crash or hang of
// its own never touches the others, and parallelism is process-level (each child is
// single-threaded and deterministic, whatever the number of jobs).
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace decal::tool {

struct ChildJob {
  std::vector<std::string> argv;  // argv[0] is the program path
  std::string log_path;           // stdout + stderr of the child, written to LOG.tmp.* then renamed
};

struct ChildResult {
  int exit_code = 0;      // the child's exit status; 128 + signal when it was killed
  int signal = 0;         // terminating signal, 0 when it exited
  double seconds = 0;     // wall time from start to exit
  std::string log;        // what it printed
  std::string spawn_error;  // non-empty when the child could not be started
};

// Runs all jobs, up to `jobs` concurrently, in input order of starting. `on_done(index,
// result)` is called in the parent as each finishes (in completion order). Returns the
// results in input order.
std::vector<ChildResult> run_processes(const std::vector<ChildJob>& jobs, int max_parallel,
                                       const std::function<void(size_t, const ChildResult&)>& on_done);

// Number of CPUs this process may run on (sched_getaffinity; at least 1).
int available_cpus();

}  // namespace decal::tool

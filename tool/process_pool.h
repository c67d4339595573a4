// Runs child processes, at most `max_parallel` at a time, for "decal batch". Each child is a
// fork + exec with its stdout and stderr captured to a log file, so one child's crash or hang
// never touches the others, and parallelism is process-level (each child is single-threaded
// and deterministic, whatever the number of jobs).
//
// Every child leads its own process group (so that a timeout or a forwarded signal reaches
// whatever it started) and gets SIGTERM when the pool's process dies, even by SIGKILL
// (PR_SET_PDEATHSIG): no calibration outlives the batch that started it.
#pragma once
#include <signal.h>

#include <functional>
#include <string>
#include <vector>

namespace decal::tool {

// SIGTERM, SIGINT and SIGHUP held pending while the guard lives (they are handled at the
// pool's waits instead of killing the process half-way); on destruction the previous mask is
// restored, so a signal still pending is then delivered with its usual action.
class TerminationSignalsHeld {
 public:
  TerminationSignalsHeld();
  ~TerminationSignalsHeld();
  TerminationSignalsHeld(const TerminationSignalsHeld&) = delete;
  TerminationSignalsHeld& operator=(const TerminationSignalsHeld&) = delete;

 private:
  sigset_t previous_;
};

struct ChildJob {
  std::vector<std::string> argv;  // argv[0] is the program path
  std::string log_path;           // stdout + stderr of the child, written to a temporary file then renamed
};

struct ChildResult {
  bool started = false;   // false: the pool stopped (termination signal) before this job's turn
  int exit_code = 0;      // the child's exit status; 128 + signal when it was killed
  int signal = 0;         // terminating signal, 0 when it exited
  bool timed_out = false;    // ran past PoolOptions::timeout_seconds: its process group was killed
  bool interrupted = false;  // killed after the pool forwarded a termination signal to it
  double seconds = 0;     // wall time from start to exit
  std::string log;        // what it printed
  std::string spawn_error;  // non-empty when the child could not be started
};

struct PoolOptions {
  int max_parallel = 1;
  double timeout_seconds = 0;  // per child; 0 = none. Then SIGTERM to its group, SIGKILL after the grace
  double grace_seconds = 3;    // from SIGTERM (timeout or forwarded signal) to SIGKILL
};

struct PoolRun {
  std::vector<ChildResult> results;  // in input order
  int signal = 0;  // the termination signal that stopped the pool (forwarded, children waited for); 0: all ran
};

// Runs the jobs in input order of starting. `on_done(index, result)` is called in the parent
// as each finishes (in completion order). A SIGTERM, SIGINT or SIGHUP of this process stops
// the starting of jobs and is forwarded to the running children, which are waited for (a
// second signal kills them at once); the caller decides what to do with PoolRun::signal.
PoolRun run_processes(const std::vector<ChildJob>& jobs, const PoolOptions& options,
                      const std::function<void(size_t, const ChildResult&)>& on_done);

// Number of CPUs this process may run on (sched_getaffinity; at least 1).
int available_cpus();

}  // namespace decal::tool

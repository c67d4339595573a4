#include "tool/process_pool.h"
#include "core/os/child_signals.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>

namespace decal::tool {

namespace {

using Clock = std::chrono::steady_clock;


// SIGTERM, SIGINT, SIGHUP, except those this process ignores (nohup's SIGHUP, SIGINT of a
// background job): those stay ignored, here and in the children.

std::string fs_parent(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// The log is written to a file without a name in the log's folder (O_TMPFILE), linked
// under its name when the child has finished: a batch killed even by SIGKILL leaves no
// temporary file. Where the file system has no O_TMPFILE, a temporary name created
// exclusively (mkostemp) beside it, renamed at the end.
struct TemporaryLog {
  int fd = -1;
  std::string tmp_path;  // empty with O_TMPFILE
};

bool open_temporary_log(const std::string& log_path, TemporaryLog* log, std::string* error) {
  const mode_t mask = ::umask(0);  // read back, as a log is as readable as any output
  ::umask(mask);
  const std::string folder = fs_parent(log_path);
  log->fd = ::open(folder.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666 & ~mask);
  if (log->fd >= 0) return true;
  std::string templ = log_path + ".tmp.XXXXXX";
  log->fd = ::mkostemp(templ.data(), O_CLOEXEC);
  if (log->fd < 0) {
    *error = "cannot write " + templ + ": " + std::strerror(errno);
    return false;
  }
  ::fchmod(log->fd, 0666 & ~mask);
  log->tmp_path = templ;
  return true;
}

// Reads the finished log and gives it its name.
std::string publish_log(const TemporaryLog& log, const std::string& log_path) {
  std::string text;
  char buf[65536];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(log.fd, buf, sizeof buf, at);
    if (n <= 0) break;
    text.append(buf, static_cast<size_t>(n));
    at += n;
  }
  if (log.tmp_path.empty()) {
    const std::string proc = "/proc/self/fd/" + std::to_string(log.fd);
    if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, log_path.c_str(), AT_SYMLINK_FOLLOW) != 0 && errno == EEXIST) {
      ::unlink(log_path.c_str());
      ::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, log_path.c_str(), AT_SYMLINK_FOLLOW);
    }
  } else if (std::rename(log.tmp_path.c_str(), log_path.c_str()) != 0) {
    std::remove(log.tmp_path.c_str());
  }
  ::close(log.fd);
  return text;
}

struct Running {
  size_t index;
  Clock::time_point start;
  std::optional<Clock::time_point> timeout_at;  // --timeout
  std::optional<Clock::time_point> kill_at;     // SIGKILL after the grace
  bool timed_out = false;
  bool interrupted = false;
  TemporaryLog log;
};

}  // namespace

TerminationSignalsHeld::TerminationSignalsHeld() {
  const sigset_t s = termination_signals();
  ::pthread_sigmask(SIG_BLOCK, &s, &previous_);
}

TerminationSignalsHeld::~TerminationSignalsHeld() { ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

PoolRun run_processes(const std::vector<ChildJob>& jobs, const PoolOptions& options,
                      const std::function<void(size_t, const ChildResult&)>& on_done) {
  PoolRun run;
  run.results.resize(jobs.size());
  const int max_parallel = std::max(1, options.max_parallel);
  const Clock::duration grace = seconds(options.grace_seconds);

  // The pool waits (sigtimedwait) for a child's end or a termination signal: both blocked.
  // The children get the mask without them, and SIGCHLD's default action (not SIG_IGN,
  // which would reap them behind the pool's back).
  ChildWaitSignals signals;
  const sigset_t& waited = signals.waited();
  const sigset_t& child_mask = signals.child_mask();

  std::map<pid_t, Running> running;
  size_t next = 0;
  const pid_t self = ::getpid();

  auto finish = [&](size_t index, ChildResult r) {
    run.results[index] = std::move(r);
    on_done(index, run.results[index]);
  };

  auto start = [&](size_t i) {
    const ChildJob& job = jobs[i];
    ChildResult failed;
    failed.started = true;
    failed.exit_code = 127;
    TemporaryLog log;
    if (!open_temporary_log(job.log_path, &log, &failed.spawn_error)) return finish(i, std::move(failed));
    const int fd = log.fd;
    // Everything the child needs is prepared before fork: it only sets itself up and execs.
    std::vector<char*> argv;
    for (const auto& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = Clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != self) ::_exit(128 + SIGTERM);  // the pool died before prctl took effect
      ::pthread_sigmask(SIG_SETMASK, &child_mask, nullptr);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      const int devnull = ::open("/dev/null", O_RDONLY);
      if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
      ::execv(argv[0], argv.data());
      const char msg[] = "decal batch: exec failed\n";
      [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg, sizeof(msg) - 1);
      ::_exit(127);
    }
    if (pid < 0) {
      failed.spawn_error = std::string("fork failed: ") + std::strerror(errno);
      ::close(fd);
      if (!log.tmp_path.empty()) std::remove(log.tmp_path.c_str());
      return finish(i, std::move(failed));
    }
    ::setpgid(pid, pid);  // also here, so that no signal to the group can precede the child's own call
    Running r{i, t0, std::nullopt, std::nullopt, false, false, log};
    if (options.timeout_seconds > 0) r.timeout_at = t0 + seconds(options.timeout_seconds);
    running.emplace(pid, std::move(r));
  };

  auto reap = [&]() {
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      auto it = running.find(pid);
      if (it == running.end()) continue;  // not ours
      const Running ran = std::move(it->second);
      running.erase(it);
      ChildResult r;
      r.started = true;
      r.seconds = std::chrono::duration<double>(Clock::now() - ran.start).count();
      if (WIFEXITED(status)) {
        r.exit_code = WEXITSTATUS(status);
      } else if (WIFSIGNALED(status)) {
        r.signal = WTERMSIG(status);
        r.exit_code = 128 + r.signal;
      }
      r.timed_out = ran.timed_out;
      r.interrupted = ran.interrupted && !ran.timed_out && r.exit_code >= 128;
      r.log = publish_log(ran.log, jobs[ran.index].log_path);
      finish(ran.index, std::move(r));
    }
  };

  auto handle = [&](int sig) {
    if (sig == SIGCHLD) return reap();
    if (run.signal != 0) {  // a second termination signal: no more waiting
      for (auto& [pid, r] : running) ::kill(-pid, SIGKILL);
      return;
    }
    run.signal = sig;
    const auto now = Clock::now();
    for (auto& [pid, r] : running) {
      r.interrupted = true;
      ::kill(-pid, sig);
      if (!r.kill_at || *r.kill_at > now + grace) r.kill_at = now + grace;
    }
  };

  auto enforce_deadlines = [&]() {
    const auto now = Clock::now();
    for (auto& [pid, r] : running) {
      if (r.timeout_at && !r.timed_out && now >= *r.timeout_at) {
        r.timed_out = true;
        ::kill(-pid, SIGTERM);
        r.kill_at = now + grace;
      }
      if (r.kill_at && now >= *r.kill_at) {
        ::kill(-pid, SIGKILL);
        r.kill_at.reset();
      }
    }
  };

  auto next_deadline = [&]() {
    std::optional<Clock::time_point> d;
    auto consider = [&](const std::optional<Clock::time_point>& t) {
      if (t && (!d || *t < *d)) d = t;
    };
    for (const auto& [pid, r] : running) {
      if (!r.timed_out) consider(r.timeout_at);
      consider(r.kill_at);
    }
    return d;
  };

  for (;;) {
    // Signals that arrived meanwhile are taken before anything new starts.
    const timespec zero{0, 0};
    for (int sig; (sig = ::sigtimedwait(&waited, nullptr, &zero)) > 0;) handle(sig);
    while (run.signal == 0 && next < jobs.size() && static_cast<int>(running.size()) < max_parallel) start(next++);
    if (running.empty()) break;
    int sig;
    if (const auto deadline = next_deadline()) {
      const auto left = std::max(Clock::duration::zero(), *deadline - Clock::now());
      const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
      const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
      sig = ::sigtimedwait(&waited, nullptr, &ts);
    } else {
      sig = ::sigwaitinfo(&waited, nullptr);
    }
    if (sig > 0) handle(sig);
    enforce_deadlines();
  }

  signals.restore();
  return run;
}

}  // namespace decal::tool

#include "validate/subprocess.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/os/child_signals.h"
#include "core/io/read_file.h"
#include "core/error.h"

namespace decal::validate {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kGraceSeconds = 2;  // from SIGTERM to SIGKILL of a stopped program


// SIGTERM, SIGINT, SIGHUP, except those this process ignores (nohup): those stay ignored.

std::string signal_name(int sig) {
  if (sig == SIGTERM) return "SIGTERM";
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGHUP) return "SIGHUP";
  return "signal " + std::to_string(sig);
}

std::string program_name(const std::vector<std::string>& argv) {
  // "python3 /usr/bin/mrcal-calibrate-cameras ..." is named after the script
  const std::string& p = argv.size() > 1 && argv[1].rfind('-', 0) != 0 ? argv[1] : argv[0];
  return std::filesystem::path(p).filename().string();
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

timespec timespec_of(Clock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::max(d, Clock::duration::zero())).count();
  return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& workdir, double timeout_seconds) {
  if (argv.empty()) throw InputError("run_process: no program");
  if (::access(argv[0].c_str(), X_OK) != 0)
    throw InputError(argv[0], 0, std::string("cannot run: ") + std::strerror(errno));
  const std::string out_path = workdir + "/.stdout", err_path = workdir + "/.stderr";
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);

  // Waited for with sigtimedwait: the program's end, or a termination signal of ours.
  ChildWaitSignals signals;
  const sigset_t& waited = signals.waited();
  const sigset_t& child_mask = signals.child_mask();
  auto restore = [&]() { signals.restore(); };
  // A termination signal that came before the start: the program is not started at all.
  const timespec zero{0, 0};
  for (int sig; (sig = ::sigtimedwait(&waited, nullptr, &zero)) > 0;)
    if (sig != SIGCHLD) {
      ::raise(sig);  // pending until the signals are no longer held
      restore();
      throw InputError("interrupted by " + signal_name(sig) + " before " + program_name(argv) + " started");
    }

  const pid_t self = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    restore();
    throw InputError(argv[0], 0, std::string("cannot fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != self) ::_exit(127);  // decal died before prctl took effect
    ::pthread_sigmask(SIG_SETMASK, &child_mask, nullptr);
    const int fo = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int fe = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int fi = ::open("/dev/null", O_RDONLY);
    if (fo < 0 || fe < 0 || fi < 0 || ::dup2(fo, 1) < 0 || ::dup2(fe, 2) < 0 || ::dup2(fi, 0) < 0 ||
        ::chdir(workdir.c_str()) != 0)
      ::_exit(127);
    ::execv(argv[0].c_str(), cargv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);

  const auto start = Clock::now();
  std::optional<Clock::time_point> timeout_at, kill_at;
  if (timeout_seconds > 0)
    timeout_at = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_seconds));
  const auto grace = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kGraceSeconds));
  bool timed_out = false;
  int stopped_by = 0;  // our termination signal, forwarded as SIGTERM
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid || (w < 0 && errno != EINTR)) break;
    const auto now = Clock::now();
    if (timeout_at && !timed_out && now >= *timeout_at) {
      timed_out = true;
      ::kill(-pid, SIGTERM);
      kill_at = now + grace;
    }
    if (kill_at && now >= *kill_at) {
      ::kill(-pid, SIGKILL);
      kill_at.reset();
    }
    const std::optional<Clock::time_point> next = kill_at ? kill_at : timed_out ? std::nullopt : timeout_at;
    int sig;
    if (next) {
      const timespec ts = timespec_of(*next - Clock::now());
      sig = ::sigtimedwait(&waited, nullptr, &ts);
    } else {
      sig = ::sigwaitinfo(&waited, nullptr);
    }
    if (sig > 0 && sig != SIGCHLD) {
      if (stopped_by == 0) {
        stopped_by = sig;
        ::kill(-pid, SIGTERM);
        if (!kill_at) kill_at = Clock::now() + grace;
      } else {
        ::kill(-pid, SIGKILL);  // a second signal: no more waiting
      }
    }
  }
  if (stopped_by != 0) ::raise(stopped_by);  // pending while held; see TempDir
  restore();

  ProcessResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_whole_file(out_path).value_or("");
  r.err = read_whole_file(err_path).value_or("");
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  if (stopped_by != 0) throw InputError(program_name(argv) + ": interrupted by " + signal_name(stopped_by));
  if (timed_out)
    throw InputError(program_name(argv) + ": no result after " + seconds_text(timeout_seconds) +
                     " s (--mrcal-timeout): stopped");
  return r;
}

TempDir::TempDir(const std::string& prefix) {
  const sigset_t held = termination_signals();
  ::pthread_sigmask(SIG_BLOCK, &held, &previous_mask_);
  const char* base = std::getenv("TMPDIR");
  std::string templ = std::string(base && *base ? base : "/tmp") + "/" + prefix + "-XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data())) {
    const int e = errno;
    ::pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
    throw InputError(templ, 0, std::string("cannot create: ") + std::strerror(e));
  }
  path_ = buf.data();
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  // A termination signal held meanwhile takes effect now, with the directory gone.
  ::pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
}

std::string last_line(const std::string& text) {
  size_t end = text.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return "";
  size_t begin = text.rfind('\n', end);
  begin = begin == std::string::npos ? 0 : begin + 1;
  return text.substr(begin, end - begin + 1);
}

}  // namespace decal::validate

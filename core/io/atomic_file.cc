#include "core/io/atomic_file.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"

namespace decal {
namespace {

// ---- temp files the signal handler removes --------------------------------------------
// A fixed table (no allocation, no locks): the handler reads it while the program may be
// in the middle of changing it, so a slot's path is complete before its flag is set and
// the flag is cleared before the temp is renamed (signals blocked around both).

constexpr int kSlots = 64;
char g_temp_path[kSlots][PATH_MAX];
volatile sig_atomic_t g_slot_used[kSlots];
constexpr int kCleanupSignals[] = {SIGTERM, SIGINT, SIGHUP};
struct sigaction g_previous[NSIG];

void remove_temps_on_signal(int sig, siginfo_t* info, void* context) {
  for (int i = 0; i < kSlots; ++i)
    if (g_slot_used[i]) ::unlink(g_temp_path[i]);
  const struct sigaction& prev = g_previous[sig];
  if (prev.sa_flags & SA_SIGINFO) {
    if (prev.sa_sigaction) prev.sa_sigaction(sig, info, context);
    return;
  }
  if (prev.sa_handler != SIG_DFL && prev.sa_handler != SIG_IGN) {
    prev.sa_handler(sig);
    return;
  }
  // The default action (termination) once this handler returns: the signal is blocked
  // while it runs, so the raise stays pending until then.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

// Installs the handler, chained to the current action, wherever it is not installed (again
// after another component replaced it); an ignored signal (nohup) stays ignored.
void install_handlers() {
  for (int sig : kCleanupSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    const bool ours = (old.sa_flags & SA_SIGINFO) && old.sa_sigaction == remove_temps_on_signal;
    if (ours || (!(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_IGN)) continue;
    g_previous[sig] = old;
    struct sigaction sa {};
    sa.sa_sigaction = remove_temps_on_signal;
    sa.sa_flags = SA_SIGINFO | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

// Blocks the cleanup signals for its lifetime.
class SignalsBlocked {
 public:
  SignalsBlocked() {
    sigset_t s;
    sigemptyset(&s);
    for (int sig : kCleanupSignals) sigaddset(&s, sig);
    ::sigprocmask(SIG_BLOCK, &s, &old_);
  }
  ~SignalsBlocked() { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t old_;
};

// ---- paths -------------------------------------------------------------------------------

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InputError(path, 0, what); }

std::string errno_text() { return std::strerror(errno); }

bool write_all(int fd, const std::string& content) {
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    left -= static_cast<size_t>(n);
  }
  return true;
}

mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

void sync_folder(const std::string& folder) {  // best effort: the renames survive a crash
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

OutputTransaction* g_open = nullptr;

}  // namespace

// ---- OutputTransaction -------------------------------------------------------------------

OutputTransaction::OutputTransaction() {
  if (g_open) throw std::logic_error("an OutputTransaction is already open");
  g_open = this;
}

OutputTransaction::~OutputTransaction() {
  discard();
  if (g_open == this) g_open = nullptr;
}

OutputTransaction* OutputTransaction::current() { return g_open; }

void OutputTransaction::input(const std::string& path, const std::string& flag) { plan_.input(path, flag); }

void OutputTransaction::output(const std::string& path, const std::string& flag) { plan_.output(path, flag); }

void OutputTransaction::folder(const std::string& dir, const std::string& flag) { plan_.folder(dir, flag); }

void OutputTransaction::check() const { plan_.check(); }

void OutputTransaction::stage(const std::string& path, const std::string& content) {
  const std::string flag = plan_.flag_of(path);
  plan_.check_output(path, flag);
  const std::string id = output_identity(path);
  for (const Staged& s : staged_)
    if (!id.empty() && output_identity(s.path) == id) fail(path, (flag.empty() ? "" : flag + ": ") + "the same file as the output " + s.path);

  const std::string temp = folder_of(path) + "/.decal-XXXXXX";
  if (temp.size() >= PATH_MAX) fail(path, "cannot write: " + std::string(std::strerror(ENAMETOOLONG)));
  install_handlers();
  int slot = -1, fd;
  {
    const SignalsBlocked blocked;
    for (int i = 0; i < kSlots && slot < 0; ++i)
      if (!g_slot_used[i]) slot = i;
    if (slot < 0) fail(path, "cannot write: more than 64 outputs at once");
    std::memcpy(g_temp_path[slot], temp.c_str(), temp.size() + 1);
    fd = ::mkstemp(g_temp_path[slot]);
    if (fd < 0) fail(path, "cannot write: " + errno_text());
    g_slot_used[slot] = 1;
  }
  staged_.push_back({path, slot});
  bool ok = write_all(fd, content) && ::fchmod(fd, new_file_mode()) == 0 && ::fsync(fd) == 0;
  int error = errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) fail(path, "cannot write: " + std::string(std::strerror(error)));  // the temp goes with the transaction
}

void OutputTransaction::remove_on_commit(const std::string& path) { removals_.push_back(path); }

void OutputTransaction::commit() {
  for (const Staged& s : staged_) plan_.check_output(s.path, plan_.flag_of(s.path));  // things may have changed during the run
  std::vector<std::string> folders;
  while (!staged_.empty()) {
    const Staged s = staged_.front();
    {
      const SignalsBlocked blocked;
      if (::rename(g_temp_path[s.slot], s.path.c_str()) != 0) fail(s.path, "cannot write: " + errno_text());
      g_slot_used[s.slot] = 0;
    }
    staged_.erase(staged_.begin());
    folders.push_back(folder_of(s.path));
  }
  for (const std::string& path : removals_) {
    struct stat st {};  // only a stale regular file (or a link) goes; never a FIFO or a device
    if (::lstat(path.c_str(), &st) == 0 && (S_ISREG(st.st_mode) || S_ISLNK(st.st_mode)) &&
        ::unlink(path.c_str()) != 0)
      fail(path, "cannot remove: " + errno_text());
    folders.push_back(folder_of(path));
  }
  removals_.clear();
  for (size_t i = 0; i < folders.size(); ++i)
    if (std::find(folders.begin(), folders.begin() + i, folders[i]) == folders.begin() + i) sync_folder(folders[i]);
  if (g_open == this) g_open = nullptr;  // closed: later writes are files of their own
}

void OutputTransaction::discard() {
  const SignalsBlocked blocked;
  for (const Staged& s : staged_) {
    ::unlink(g_temp_path[s.slot]);
    g_slot_used[s.slot] = 0;
  }
  staged_.clear();
}

// ---- single files and stdout ---------------------------------------------------------------

void write_file_atomic(const std::string& path, const std::string& content) {
  if (OutputTransaction* open = OutputTransaction::current()) {
    open->stage(path, content);
    return;
  }
  OutputTransaction single;
  single.stage(path, content);
  single.commit();
}

void write_stdout(const std::string& text) {
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
    throw InputError("stdout", 0, "cannot write: " + std::string(errno ? std::strerror(errno) : "write error"));
}

}  // namespace decal

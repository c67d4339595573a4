#include "tool/process_pool.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace decal::tool {

namespace {

using Clock = std::chrono::steady_clock;

struct Running {
  size_t index;
  Clock::time_point start;
  std::string tmp_log;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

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

std::vector<ChildResult> run_processes(const std::vector<ChildJob>& jobs, int max_parallel,
                                       const std::function<void(size_t, const ChildResult&)>& on_done) {
  std::vector<ChildResult> results(jobs.size());
  std::map<pid_t, Running> running;
  size_t next = 0;
  if (max_parallel < 1) max_parallel = 1;

  auto finish = [&](size_t index, ChildResult r) {
    results[index] = std::move(r);
    on_done(index, results[index]);
  };

  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < max_parallel) {
      const size_t i = next++;
      const ChildJob& job = jobs[i];
      const std::string tmp = job.log_path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(i);
      // Everything the child needs is prepared before fork: it only dup2s and execs.
      std::vector<char*> argv;
      for (const auto& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) {
        ChildResult r;
        r.exit_code = 127;
        r.spawn_error = "cannot write " + tmp + ": " + std::strerror(errno);
        finish(i, std::move(r));
        continue;
      }
      const auto start = Clock::now();
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
        const int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
        ::execv(argv[0], argv.data());
        const char msg[] = "decal batch: exec failed\n";
        [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg, sizeof(msg) - 1);
        ::_exit(127);
      }
      ::close(fd);
      if (pid < 0) {
        ChildResult r;
        r.exit_code = 127;
        r.spawn_error = std::string("fork failed: ") + std::strerror(errno);
        std::remove(tmp.c_str());
        finish(i, std::move(r));
        continue;
      }
      running[pid] = {i, start, tmp};
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;  // ECHILD: nothing left (should not happen)
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;  // not ours
    const Running run = it->second;
    running.erase(it);
    ChildResult r;
    r.seconds = std::chrono::duration<double>(Clock::now() - run.start).count();
    if (WIFEXITED(status)) {
      r.exit_code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      r.signal = WTERMSIG(status);
      r.exit_code = 128 + r.signal;
    }
    r.log = slurp(run.tmp_log);
    if (std::rename(run.tmp_log.c_str(), jobs[run.index].log_path.c_str()) != 0) std::remove(run.tmp_log.c_str());
    finish(run.index, std::move(r));
  }
  return results;
}

}  // namespace decal::tool

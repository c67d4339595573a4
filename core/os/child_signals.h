// The signal set-up of a process that runs children and waits for them with sigtimedwait:
// the termination signals (SIGTERM, SIGINT, SIGHUP, except those the process ignores, as
// under nohup) and SIGCHLD are blocked so that they are waited for, not delivered; SIGCHLD
// gets its default action (SIG_IGN would reap the children behind the waiter's back); the
// children are given the mask without them. Shared by batch's process pool and validate's
// mrcal subprocess.
#pragma once
#include <signal.h>

namespace decal {

inline sigset_t termination_signals() {
  sigset_t s;
  sigemptyset(&s);
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    struct sigaction current = {};
    if (::sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
    sigaddset(&s, sig);
  }
  return s;
}

class ChildWaitSignals {
 public:
  ChildWaitSignals() : waited_(termination_signals()) {
    sigaddset(&waited_, SIGCHLD);
    ::pthread_sigmask(SIG_BLOCK, &waited_, &previous_mask_);
    child_mask_ = previous_mask_;
    for (int s : {SIGTERM, SIGINT, SIGHUP, SIGCHLD})
      if (sigismember(&waited_, s)) sigdelset(&child_mask_, s);
    struct sigaction default_chld = {};
    default_chld.sa_handler = SIG_DFL;
    ::sigaction(SIGCHLD, &default_chld, &previous_chld_);
  }
  ~ChildWaitSignals() { restore(); }
  ChildWaitSignals(const ChildWaitSignals&) = delete;
  ChildWaitSignals& operator=(const ChildWaitSignals&) = delete;

  // The signals to wait for, and the mask a child starts with.
  const sigset_t& waited() const { return waited_; }
  const sigset_t& child_mask() const { return child_mask_; }
  // Back to the process's previous mask and SIGCHLD action (once; later calls do nothing).
  void restore() {
    if (restored_) return;
    restored_ = true;
    ::sigaction(SIGCHLD, &previous_chld_, nullptr);
    ::pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
  }

 private:
  sigset_t waited_, previous_mask_, child_mask_;
  struct sigaction previous_chld_ = {};
  bool restored_ = false;
};

}  // namespace decal

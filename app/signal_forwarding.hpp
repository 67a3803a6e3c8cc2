#pragma once
// While a parent runs member processes (a sweep's or an ensemble's builds), a SIGTERM, SIGINT,
// SIGHUP or SIGQUIT sent to the parent alone is passed on to every running member, and no new
// one is started; once they have stopped, the parent ends by the same signal (finish()). With
// PR_SET_PDEATHSIG (core/child_process.hpp) for a SIGKILL, killing the parent stops its
// members: none keeps running on its own beside a `--resume` started later.
#include <csignal>
#include <sys/types.h>

namespace sfs::app {

class SignalForwarding {
public:
  SignalForwarding();  ///< installs the handlers (one object at a time)
  ~SignalForwarding(); ///< restores the earlier handlers
  SignalForwarding(const SignalForwarding&) = delete;
  SignalForwarding& operator=(const SignalForwarding&) = delete;

  /// Starts a member with the signals held back, so that one arriving meanwhile reaches it
  /// too: `start` returns the pid it started.
  template <class Start>
  pid_t start(Start&& start) {
    Blocked b;
    const pid_t pid = start();
    add(pid);
    return pid;
  }
  /// The member has ended (reaped).
  void remove(pid_t pid);
  /// The signal received (0: none).
  [[nodiscard]] int received() const;
  /// When a signal was received: restores its default action and raises it (does not return).
  void finish() const;

private:
  struct Blocked {
    Blocked();
    ~Blocked();
    sigset_t previous;
  };
  void add(pid_t pid);
  struct sigaction saved_[4];
};

}  // namespace sfs::app

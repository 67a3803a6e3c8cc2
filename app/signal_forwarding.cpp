#include "app/signal_forwarding.hpp"

#include <cerrno>
#include <unistd.h>

#include "core/errors.hpp"

namespace sfs::app {

namespace {

constexpr int forwarded[4] = {SIGTERM, SIGINT, SIGHUP, SIGQUIT};
constexpr int max_members = 1024;  // --jobs is at most 1024

// The handler's state: plain globals, since a handler may touch nothing else.
pid_t members[max_members];
volatile std::sig_atomic_t received_signal = 0;

void forward(int sig) {
  const int saved = errno;
  received_signal = sig;
  for (const pid_t pid : members)
    if (pid > 0) ::kill(pid, sig);
  errno = saved;
}

sigset_t forwarded_set() {
  sigset_t s;
  sigemptyset(&s);
  for (const int sig : forwarded) sigaddset(&s, sig);
  return s;
}

}  // namespace

SignalForwarding::Blocked::Blocked() {
  const sigset_t s = forwarded_set();
  ::pthread_sigmask(SIG_BLOCK, &s, &previous);
}

SignalForwarding::Blocked::~Blocked() { ::pthread_sigmask(SIG_SETMASK, &previous, nullptr); }

SignalForwarding::SignalForwarding() {
  for (auto& p : members) p = 0;
  received_signal = 0;
  struct sigaction a {};
  a.sa_handler = forward;
  sigemptyset(&a.sa_mask);
  a.sa_flags = 0;  // no SA_RESTART: a wait returns at once with EINTR
  for (int k = 0; k < 4; ++k) ::sigaction(forwarded[k], &a, &saved_[k]);
}

SignalForwarding::~SignalForwarding() {
  for (int k = 0; k < 4; ++k) ::sigaction(forwarded[k], &saved_[k], nullptr);
}

void SignalForwarding::add(pid_t pid) {
  for (auto& p : members)
    if (p == 0) {
      p = pid;
      return;
    }
  throw RuntimeError("more than " + std::to_string(max_members) + " member processes at once");
}

void SignalForwarding::remove(pid_t pid) {
  Blocked b;
  for (auto& p : members)
    if (p == pid) p = 0;
}

int SignalForwarding::received() const { return received_signal; }

void SignalForwarding::finish() const {
  const int sig = received_signal;
  if (sig == 0) return;
  struct sigaction a {};
  a.sa_handler = SIG_DFL;
  sigemptyset(&a.sa_mask);
  ::sigaction(sig, &a, nullptr);
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &s, nullptr);
  ::raise(sig);
}

}  // namespace sfs::app

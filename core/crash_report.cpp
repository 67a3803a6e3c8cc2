#include "core/crash_report.hpp"

#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

#include "core/child_process.hpp"

namespace sfs {

namespace {

constexpr int crash_signals[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT};

// Made before any crash: a signal handler may only write bytes that are already there.
char message_head[256];
char message_tail[512];
char signal_names[sizeof(crash_signals) / sizeof(int)][16];
// A stack of its own, so that a stack overflow can still be reported.
alignas(16) char alternate_stack[64 * 1024];
// A copy of stderr as it was at the start: a library's lines may be captured meanwhile
// (core/library_output.hpp), a crash's never.
int report_fd = STDERR_FILENO;

void write_all(const char* text) {
  for (std::size_t left = std::strlen(text); left > 0;) {
    const ssize_t n = ::write(report_fd, text, left);
    if (n <= 0) return;
    text += n, left -= static_cast<std::size_t>(n);
  }
}

void on_crash(int sig) {
  write_all(message_head);
  for (std::size_t i = 0; i < sizeof(crash_signals) / sizeof(int); ++i)
    if (crash_signals[i] == sig) write_all(signal_names[i]);
  write_all(message_tail);
  // End by the same signal, with its default action (exit status, core dump).
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void copy_text(char* to, std::size_t size, const std::string& from) {
  std::strncpy(to, from.c_str(), size - 1);
  to[size - 1] = '\0';
}

}  // namespace

void install_crash_report(const std::string& command) {
  copy_text(message_head, sizeof message_head, "error: sfsreport " + command + " crashed (");
  copy_text(message_tail, sizeof message_tail,
            ", in this program or a library it calls); outputs committed before are kept, and the next command on "
            "the folder finishes or drops what this one left. Please report it, with the folder's run.log.\n");
  for (std::size_t i = 0; i < sizeof(crash_signals) / sizeof(int); ++i)
    copy_text(signal_names[i], sizeof signal_names[i], signal_name(crash_signals[i]));
  if (const int fd = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3); fd >= 0) report_fd = fd;
  stack_t stack{};
  stack.ss_sp = alternate_stack;
  stack.ss_size = sizeof alternate_stack;
  ::sigaltstack(&stack, nullptr);
  struct sigaction action {};
  action.sa_handler = on_crash;
  action.sa_flags = SA_ONSTACK | SA_NODEFER | SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (const int sig : crash_signals) ::sigaction(sig, &action, nullptr);
}

void drop_crash_report() {
  for (const int sig : crash_signals) ::signal(sig, SIG_DFL);
}

}  // namespace sfs

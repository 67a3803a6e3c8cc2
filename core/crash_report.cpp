#include "core/crash_report.hpp"

#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <unistd.h>

#include "core/child_process.hpp"

namespace sfs {

namespace {

// The signals reported: the crashes, and a CPU time limit (ulimit -t) reached, which ends a
// process as silently.
constexpr int reported_signals[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT, SIGXCPU};
constexpr std::size_t reported_count = sizeof(reported_signals) / sizeof(int);

// Made before any crash: a signal handler may only write bytes that are already there.
char messages[reported_count][768];
// A copy of stderr as it was at the start: a library's lines may be captured meanwhile
// (core/library_output.hpp), a crash's never.
int report_fd = STDERR_FILENO;
constexpr std::size_t alternate_stack_size = 64 * 1024;

void write_all(const char* text) {
  for (std::size_t left = std::strlen(text); left > 0;) {
    const ssize_t n = ::write(report_fd, text, left);
    if (n <= 0) return;
    text += n, left -= static_cast<std::size_t>(n);
  }
}

void on_signal(int sig) {
  for (std::size_t i = 0; i < reported_count; ++i)
    if (reported_signals[i] == sig) write_all(messages[i]);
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
  for (std::size_t i = 0; i < reported_count; ++i) {
    const int sig = reported_signals[i];
    const std::string what =
        sig == SIGXCPU ? "was stopped by its CPU time limit (" + signal_name(sig) + ", ulimit -t)"
                       : "crashed (" + signal_name(sig) + ", in this program or a library it calls)";
    copy_text(messages[i], sizeof messages[i],
              "error: sfsreport " + command + " " + what + "; outputs committed before are kept, and the next command on " +
                  "the folder finishes or drops what this one left." +
                  (sig == SIGXCPU ? std::string() : " Please report it, with the folder's run.log.") + "\n");
  }
  if (const int fd = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3); fd >= 0) report_fd = fd;
  give_this_thread_a_crash_stack();
  struct sigaction action {};
  action.sa_handler = on_signal;
  action.sa_flags = SA_ONSTACK | SA_NODEFER | SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (const int sig : reported_signals) ::sigaction(sig, &action, nullptr);
}

void give_this_thread_a_crash_stack() {
  // A stack of its own for the handler, so that a stack overflow (in any thread: an OpenMP
  // worker's is small) can still be reported. One per thread, kept for the thread's life.
  thread_local std::unique_ptr<char[]> stack_memory;
  if (stack_memory) return;
  stack_memory = std::make_unique<char[]>(alternate_stack_size);
  stack_t stack{};
  stack.ss_sp = stack_memory.get();
  stack.ss_size = alternate_stack_size;
  ::sigaltstack(&stack, nullptr);
}

void drop_crash_report() {
  for (const int sig : reported_signals) ::signal(sig, SIG_DFL);
}

}  // namespace sfs

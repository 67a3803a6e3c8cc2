#pragma once
// Child processes started from an argument vector: nothing a user or a file supplies ever
// passes through a shell, so a folder named `x'; rm -rf ~; '` is just a name. A child dies
// with the thread that started it (PR_SET_PDEATHSIG): a build killed with SIGKILL leaves no
// member or render running on without it (docs/design.md §13).
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace sfs {

/// A started child process.
struct Child {
  pid_t pid = -1;
};

struct SpawnOptions {
  /// "K=V" entries added to (or replacing those of) this process's environment.
  std::vector<std::string> env;
  /// Descriptors the child keeps open (e.g. a folder's lock, RunLock::descriptor()).
  std::vector<int> keep_fds;
  /// SIGTERM to the child when the thread that started it ends.
  bool die_with_parent = true;
  /// A descriptor the child's standard error goes to (-1: this process's).
  int stderr_fd = -1;
};

/// Starts argv[0] (searched on PATH when it has no '/') with argv. Throws RuntimeError when
/// the program cannot be started.
[[nodiscard]] Child spawn(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// Waits for the child; its exit code (128 + signal when killed).
int wait_for(Child c);

/// Ends the child: SIGTERM, then SIGKILL if it has not ended within `grace_seconds` (a child
/// that ignores SIGTERM, such as an X server stuck in its own shutdown, is never waited on
/// for ever). Its exit code as wait_for gives it.
int stop(Child c, double grace_seconds);

/// Waits for the child at most `seconds`: its exit code, or nothing when it ran past them, in
/// which case it has been ended with stop().
[[nodiscard]] std::optional<int> wait_within(Child c, double seconds);

/// spawn then wait_for.
int run_process(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// Whether a program is on PATH (no shell involved).
[[nodiscard]] bool on_path(const std::string& program);

/// A signal's name ("SIGSEGV"), or "signal N" for one without.
[[nodiscard]] std::string signal_name(int sig);

/// This executable's own path (/proc/self/exe).
[[nodiscard]] std::string self_executable();

}  // namespace sfs

#include "core/child_process.hpp"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <optional>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/errors.hpp"

extern char** environ;

namespace sfs {

namespace {

/// The directories of PATH, in order.
std::vector<std::string> path_dirs() {
  std::vector<std::string> out;
  const char* path = std::getenv("PATH");
  if (!path) return out;
  const std::string p(path);
  std::size_t start = 0;
  while (start <= p.size()) {
    const auto colon = p.find(':', start);
    const std::string dir = p.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (!dir.empty()) out.push_back(dir);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return out;
}

/// The file a program name runs: itself when it names a path, else the first on PATH.
std::optional<std::string> program_file(const std::string& program) {
  if (program.find('/') != std::string::npos) return program;
  for (const auto& dir : path_dirs()) {
    const auto candidate = (std::filesystem::path(dir) / program).string();
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

}  // namespace

Child spawn(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty()) throw RuntimeError("spawn: no program given");
  const auto file = program_file(argv[0]);
  if (!file) throw RuntimeError("cannot start '" + argv[0] + "': not found on PATH");
  // Everything the child needs is made here: between fork and exec it may only call
  // async-signal-safe functions (other threads of this process may hold the allocator's lock).
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::map<std::string, std::string> vars;  // ours, with options.env's entries added or replaced
  for (char** e = environ; e && *e; ++e) {
    const std::string kv(*e);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) vars[kv.substr(0, eq)] = kv;
  }
  for (const auto& kv : options.env) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw RuntimeError("spawn: environment entry '" + kv + "' is not K=V");
    vars[kv.substr(0, eq)] = kv;
  }
  std::vector<std::string> flat;
  for (const auto& [k, kv] : vars) flat.push_back(kv);
  std::vector<char*> envp;
  for (auto& kv : flat) envp.push_back(kv.data());
  envp.push_back(nullptr);
  // The exec's failure comes back through a pipe that the exec itself closes.
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) throw RuntimeError(std::string("cannot start '" + argv[0] + "': ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]), ::close(report[1]);
    throw RuntimeError("cannot start '" + argv[0] + "': " + std::strerror(e));
  }
  if (pid == 0) {
    if (options.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(128 + SIGTERM);  // the parent died before prctl
    }
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);  // a parent forwarding signals blocks them around spawn
    for (const int fd : options.keep_fds) ::fcntl(fd, F_SETFD, 0);
    if (options.stderr_fd >= 0) ::dup2(options.stderr_fd, 2);
    ::execve(file->c_str(), args.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] const auto n = ::write(report[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(report[1]);
  int e = 0;
  ssize_t n = 0;
  while ((n = ::read(report[0], &e, sizeof e)) < 0 && errno == EINTR) {
  }
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof e)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw RuntimeError("cannot start '" + argv[0] + "': " + std::strerror(e));
  }
  return Child{pid};
}

namespace {

/// An exit status as wait_for reports it: the exit code, or 128 + the signal.
int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

/// The child's exit code if it ends within `seconds` (polled every 10 ms), else nothing.
std::optional<int> ended_within(Child c, double seconds) {
  for (double waited = 0;; waited += 0.01) {
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) return exit_code(status);
    if (r < 0 && errno != EINTR) return 127;
    if (waited >= seconds) return std::nullopt;
    ::usleep(10000);
  }
}

}  // namespace

int wait_for(Child c) {
  int status = 0;
  while (::waitpid(c.pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return exit_code(status);
}

int stop(Child c, double grace_seconds) {
  ::kill(c.pid, SIGTERM);
  if (const auto code = ended_within(c, grace_seconds)) return *code;
  ::kill(c.pid, SIGKILL);
  return wait_for(c);
}

std::optional<int> wait_within(Child c, double seconds) {
  if (const auto code = ended_within(c, seconds)) return code;
  (void)stop(c, 5.0);
  return std::nullopt;
}

int run_process(const std::vector<std::string>& argv, const SpawnOptions& options) { return wait_for(spawn(argv, options)); }

bool on_path(const std::string& program) { return program.find('/') == std::string::npos && program_file(program); }

std::string self_executable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

}  // namespace sfs

namespace sfs {

std::string signal_name(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

}  // namespace sfs

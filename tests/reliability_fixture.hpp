#pragma once
// The fixture of the reliability tests (tests/test_reliability*.cpp): the sfsreport binary run
// without a shell (optionally with a full disk), and one small built run folder shared by the
// tests of a process, each test working on its own copy.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/sha256.hpp"
#include "test_util.hpp"

namespace sfs::test {

namespace fs = std::filesystem;

/// Where a started binary's output goes: one file per test process.
inline fs::path binary_output_file() { return fs::temp_directory_path() / ("sfs_rel_out_" + std::to_string(::getpid())); }

/// Starts the sfsreport binary with argv (no shell), optionally with the file size limited to
/// `fsize` bytes (a full disk: writes beyond it fail with EFBIG); its pid. Its output goes to
/// binary_output_file().
inline pid_t start_binary(const std::vector<std::string>& args, long fsize = -1, const std::vector<std::string>& env = {},
                          const fs::path& cwd = {}) {
  const fs::path out = binary_output_file();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (fsize >= 0) {
      const rlimit lim{static_cast<rlim_t>(fsize), static_cast<rlim_t>(fsize)};
      ::setrlimit(RLIMIT_FSIZE, &lim);
      std::signal(SIGXFSZ, SIG_IGN);
    }
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1), ::dup2(fd, 2);
    ::setenv("SFS_PRESETS_DIR", SFS_SOURCE_DIR "/presets", 1);
    for (const auto& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
    std::vector<char*> argv = {const_cast<char*>(SFS_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(SFS_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for a started binary: its exit code (128 + signal when killed) and output.
inline CommandResult finish_binary(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  CommandResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), {}};
  const fs::path out = binary_output_file();
  std::error_code ec;
  if (fs::exists(out)) r.output = sfs::read_text(out), fs::remove(out, ec);
  return r;
}

/// Runs the sfsreport binary, killed (SIGKILL, exit 137) if it runs longer than `seconds`: for
/// inputs that could hang a reader.
inline CommandResult run_binary_within(double seconds, const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  const pid_t pid = start_binary(args, -1, env);
  for (double t = 0; t < seconds; t += 0.05) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      CommandResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), {}};
      std::error_code ec;
      if (fs::exists(binary_output_file())) r.output = sfs::read_text(binary_output_file()), fs::remove(binary_output_file(), ec);
      return r;
    }
    ::usleep(50000);
  }
  ::kill(pid, SIGKILL);
  CommandResult r = finish_binary(pid);
  r.output = "(killed after " + std::to_string(seconds) + " s) " + r.output;
  return r;
}

/// Runs the sfsreport binary (start_binary, then finish_binary).
inline CommandResult run_binary(const std::vector<std::string>& args, long fsize = -1, const std::vector<std::string>& env = {},
                                const fs::path& cwd = {}) {
  return finish_binary(start_binary(args, fsize, env, cwd));
}

/// The preset of the shared run folder: `ci`, 3 t0, small figures.
inline std::vector<std::string> small_ci_preset() {
  return {"-p", "ci", "--set", "run.duration=3", "--set", "sampling.t_end=3", "--set", "run.checkpoint_every=4000",
          "--set", "render.width=400", "--set", "render.height=300", "--set", "render.font_size=12"};
}

/// `sfsreport ARGS` for a command that takes the small ci preset: COMMAND, the preset, then TAIL.
inline std::vector<std::string> with_small_ci(const std::string& command, const std::vector<std::string>& tail) {
  std::vector<std::string> a = {"--quiet", command};
  for (const auto& s : small_ci_preset()) a.push_back(s);
  a.insert(a.end(), tail.begin(), tail.end());
  return a;
}

/// Every file under dir (relative name -> SHA-256), temporaries included: what a refused or
/// failed command must leave as it was.
inline std::map<std::string, std::string> file_hashes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = sfs::sha256_file(e.path());
  return out;
}

/// One small built run folder shared by the tests (each works on its own copy).
class Reliability : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto r = run_binary(with_small_ci("build", {"-o", (dir_->path() / "good").string()}));
    // Reported by every test: a failure in SetUpTestSuite would read as "skipped".
    if (r.exit_code != 0) setup_error_ = "building the shared run folder failed: " + r.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }
  static inline std::string setup_error_;
  /// A fresh copy of the good run folder.
  static fs::path copy(const std::string& name) {
    const fs::path to = dir_->path() / name;
    fs::remove_all(to);
    fs::copy(dir_->path() / "good", to, fs::copy_options::recursive);
    fs::remove(to / ".lock");
    return to;
  }
  static inline std::unique_ptr<TempDir> dir_;
};

}  // namespace sfs::test

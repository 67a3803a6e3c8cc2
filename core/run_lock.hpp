#pragma once
// One writer per run folder (README, "Reliability"): every command that writes into a
// folder holds an advisory lock on DIR/.lock (flock) for as long as it runs; a second
// writer is refused at once with a message naming the folder. A child process that the
// holder starts for the same folder (the render stage's Xvfb fallback) is told so through
// SFS_LOCK_HELD and does not lock again.
#include <filesystem>

namespace sfs {

class RunLock {
public:
  /// Locks dir (created if needed); throws RuntimeError when another process holds it.
  explicit RunLock(const std::filesystem::path& dir);
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock();

  /// The environment entry a child started for this folder inherits the lock with.
  [[nodiscard]] std::string child_environment() const;

private:
  std::filesystem::path dir_;
  int fd_ = -1;
};

}  // namespace sfs

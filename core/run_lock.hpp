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

/// Checks an output folder before anything is written to it: not empty, not the root, and
/// either new, empty, or an sfsreport run folder (run.log with preset.json, .stamps or the
/// checkpoints of an interrupted simulation);
/// `force` allows a folder of other files. `members` (sweep, --realisations) also allows a
/// folder whose only entries are sfsreport run folders named as its members (member-K,
/// realisation-K; not links), e.g. finished runs copied in for --reuse-fields.
/// Throws ConfigError naming the folder.
void check_output_folder(const std::filesystem::path& dir, bool force, bool members = false);

}  // namespace sfs

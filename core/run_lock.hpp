#pragma once
// One writer per folder (docs/design.md §13): every command that writes into a folder holds
// an advisory lock on DIR/.lock (flock) for as long as it runs; a second writer is refused at
// once with a message naming the folder. A command that only reads another folder (the runs
// of `report --compare`, the packing of `lammps export --from`) holds a shared lock on it, so
// that it never reads what a writer is replacing.
//
// A child started for a folder whose lock its parent holds (the render stage's Xvfb
// fallback, a sweep's member builds) takes the lock over from an inherited file descriptor:
// the parent keeps the locked descriptor open in the child (SpawnOptions::keep_fds) and names
// it in SFS_LOCK_FD. The child takes it only when that descriptor is this folder's .lock (the
// same file) and holds its flock — flock succeeds on it only for the open file the lock was
// taken on — so an outside process cannot forge it by setting the variable.
#include <filesystem>
#include <string>

namespace sfs {

class RunLock {
public:
  enum class Mode { exclusive, shared };

  /// Locks dir (exclusive: created if needed). Throws RuntimeError when another process holds
  /// it, ConfigError when DIR/.lock is a link.
  explicit RunLock(const std::filesystem::path& dir, Mode mode = Mode::exclusive);
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock(RunLock&& other) noexcept;
  ~RunLock();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  /// Whether the lock was handed down by the parent process (which then did the folder's
  /// cleanup, and may have work of its own in it).
  [[nodiscard]] bool inherited() const { return inherited_; }
  /// The locked descriptor a child keeps open to take the lock over, and the environment
  /// entry that names it (core/child_process.hpp, SpawnOptions).
  [[nodiscard]] int descriptor() const { return fd_; }
  [[nodiscard]] std::string child_environment() const;

private:
  std::filesystem::path dir_;
  int fd_ = -1;
  bool inherited_ = false;
};

}  // namespace sfs

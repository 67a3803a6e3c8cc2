#pragma once
// One writer per folder (docs/design.md §13): every command that writes into a folder holds
// an advisory lock on DIR/.lock (flock) for as long as it runs; a second writer is refused at
// once with a message naming the folder. A command that only reads another folder (the runs
// of `report --compare`, the packing of `lammps export --from`) holds a shared lock on it, so
// that it never reads what a writer is replacing.
//
// A child started for a folder whose lock its parent holds (the render stage's Xvfb
// fallback, a sweep's member builds) takes the lock over from an inherited file descriptor:
// the parent keeps the locked descriptors open in the child (SpawnOptions::keep_fds) and names
// them in SFS_LOCK_FD (".lock's:the folder's"). Where the folder's own flock is held, the
// child takes the lock only from a descriptor of the folder that holds it — flock succeeds on
// it only for the open file the lock was taken on — so an outside process cannot forge it by
// setting the variable, even with a .lock of its own put in place of the real one; elsewhere
// .lock's descriptor must hold .lock's flock in the same way (inherited_lock in run_lock.cpp).
//
// A lock handed down is taken over by one process only. Every child given the same
// descriptors shares the same open files, so flock alone cannot tell two of them apart (the
// fifteenth review's 72: a holder that handed its lock to two commands got two writers).
// The child that takes a lock over therefore also takes the writer's token, a POSIX record
// lock on .lock, which belongs to a process, not to an open file: the second child finds it
// taken and is refused. A holder that hands its own token on to a child (a member's render
// under Xvfb) lends it for the child's life (RunLock::Lending) and takes it back after.
// Where flock is emulated with record locks (NFS), the token would clash with the holder's
// own lock, so it is taken only where the folder's directory flock is held (never on NFS):
// there, two children given one lock are not told apart.
//
// The lock is taken on the folder itself as well (a flock on its directory, in the same mode):
// .lock is a name that a user can delete while a writer holds it, and a second writer would
// then lock a fresh .lock beside the first. The directory cannot be swapped under a running
// command that way. Where the file system refuses flock on a directory (NFS emulates flock
// with byte-range locks, which a directory opened for reading cannot take), .lock alone
// decides, as before.
#include <filesystem>
#include <cstdint>
#include <string>
#include <vector>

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
  /// The locked descriptors (.lock's, and the folder's where it has one) a child keeps open to
  /// take the lock over, and the environment entry that names them (core/child_process.hpp,
  /// SpawnOptions).
  [[nodiscard]] std::vector<int> descriptors() const;
  [[nodiscard]] std::string child_environment() const;

  /// While it lives, a child started with this lock may take the writer's token over, which
  /// this process holds where it took the lock over itself; take_back() (at the latest its
  /// destructor) takes it again, and throws RuntimeError when another process has it then.
  class Lending {
  public:
    explicit Lending(const RunLock* lock);
    Lending(const Lending&) = delete;
    Lending& operator=(const Lending&) = delete;
    ~Lending();
    void take_back();

  private:
    const RunLock* lock_;
    bool lent_ = false;
  };

  /// Throws RuntimeError when this process holds a lock on dir (by the same path) and the
  /// folder now at that path is not the one it locked: it was moved or replaced while the
  /// command ran. Called before a commit moves anything in (core/output_set.hpp).
  static void refuse_if_moved(const std::filesystem::path& dir);

private:
  /// Takes the directory's flock after .lock's; throws, releasing both, when another process
  /// holds it.
  void lock_the_folder_itself(Mode mode);
  /// Records the locked directory's identity for refuse_if_moved.
  void register_held();
  void release();

  std::filesystem::path dir_;
  int fd_ = -1;
  int dir_fd_ = -1;  ///< the folder's own flock (-1 where the file system has none, or inherited)
  int token_fd_ = -1;  ///< the writer's token (a record lock on .lock) of a lock taken over, else -1
  bool inherited_ = false;
  std::uint64_t registration_ = 0;  ///< in the process's list of held locks (0: none)
};

}  // namespace sfs

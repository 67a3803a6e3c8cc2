#include "core/run_lock.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace sfs {

namespace fs = std::filesystem;

namespace {

constexpr const char* lock_fd_variable = "SFS_LOCK_FD";

/// The descriptor SFS_LOCK_FD names, when it is the open file of dir's .lock that holds its
/// exclusive flock; else -1. The variable is removed, and the descriptor closed on exec again,
/// so that only a lock passed on explicitly reaches a grandchild.
int inherited_descriptor(const fs::path& lock) {
  const char* text = std::getenv(lock_fd_variable);
  if (!text) return -1;
  char* end = nullptr;
  const long fd = std::strtol(text, &end, 10);
  ::unsetenv(lock_fd_variable);
  if (end == text || *end != '\0' || fd < 3 || fd > 1 << 20) return -1;
  struct stat held{}, here{};
  if (::fstat(static_cast<int>(fd), &held) != 0 || ::lstat(lock.c_str(), &here) != 0 || !S_ISREG(here.st_mode) ||
      held.st_dev != here.st_dev || held.st_ino != here.st_ino)
    return -1;
  // Handed down only if .lock is held exclusively already: a fresh open of it must fail to
  // take even a shared lock. (A descriptor opened by anyone on a lock nobody holds, or a
  // reader's shared one, would pass the flock below, which converts a lack or a shared lock
  // into a writer's, and the command would skip the folder's recovery as a child does.) Then
  // the flock succeeds only for the open file that holds the lock (a no-op), and fails for
  // any other.
  const int probe = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (probe < 0) return -1;
  const bool locked = ::flock(probe, LOCK_SH | LOCK_NB) != 0;
  ::close(probe);  // (releases it where it took it)
  if (!locked) return -1;
  if (::flock(static_cast<int>(fd), LOCK_EX | LOCK_NB) != 0) return -1;
  ::fcntl(static_cast<int>(fd), F_SETFD, FD_CLOEXEC);
  return static_cast<int>(fd);
}

}  // namespace

RunLock::RunLock(const fs::path& dir, Mode mode) : dir_(dir) {
  const fs::path lock = dir / ".lock";
  std::error_code ec;
  if (mode == Mode::exclusive) {
    fd_ = inherited_descriptor(lock);
    if (fd_ >= 0) {
      inherited_ = true;
      return;
    }
    fs::create_directories(dir, ec);
    if (ec) throw RuntimeError("cannot create folder '" + dir.string() + "': " + ec.message());
  }
  // Never through a link: .lock is opened (and created) in this folder only.
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0 && errno == ELOOP)
    throw ConfigError("'" + lock.string() + "' is a symbolic link: sfsreport writes no file of a folder through a link");
  if (fd_ < 0 && mode == Mode::shared && (errno == EACCES || errno == EROFS)) {
    // A folder this user may not write: read-only for every sfsreport of this user too, so
    // there is no writer to exclude; read its lock when it has one.
    fd_ = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd_ < 0) return;
  }
  if (fd_ < 0) throw RuntimeError("cannot open the lock file '" + lock.string() + "': " + std::strerror(errno));
  if (::flock(fd_, (mode == Mode::shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw RuntimeError("folder '" + dir.string() + "' is in use by another sfsreport process; wait for it to finish" +
                         (mode == Mode::shared ? std::string() : ", or write to another folder"));
    throw RuntimeError("cannot lock folder '" + dir.string() + "': " + std::strerror(e));
  }
  lock_the_folder_itself(mode);
  // A reader may not finish a killed command's commit (that needs the writer's lock), nor
  // read the half-moved set it left: refused, with what finishes it.
  struct stat record{};
  if (mode == Mode::shared && ::lstat((dir / commit_record_file).c_str(), &record) == 0) {
    release();
    throw RuntimeError("folder '" + dir.string() + "' holds the half-committed outputs of a killed command; run `sfsreport report " +
                       dir.string() + "` (any command that writes the folder finishes the commit), then read it again");
  }
}

void RunLock::lock_the_folder_itself(Mode mode) {
  dir_fd_ = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) return;  // (a folder this user may enter but not list: .lock decides)
  if (::flock(dir_fd_, (mode == Mode::shared ? LOCK_SH : LOCK_EX) | LOCK_NB) == 0) return;
  const int e = errno;
  ::close(dir_fd_);
  dir_fd_ = -1;
  if (e != EWOULDBLOCK) return;  // no flock on directories here (NFS): .lock decides
  release();
  throw RuntimeError("folder '" + dir_.string() +
                     "' is in use by another sfsreport process, which holds the folder itself: its .lock was removed or "
                     "replaced while that process ran; wait for it to finish" +
                     (mode == Mode::shared ? std::string() : ", or write to another folder"));
}

void RunLock::release() {
  // Closing releases a flock, unless a child still holds the same open file.
  if (dir_fd_ >= 0) ::close(dir_fd_);
  if (fd_ >= 0) ::close(fd_);
  dir_fd_ = fd_ = -1;
}

RunLock::RunLock(RunLock&& other) noexcept
    : dir_(std::move(other.dir_)), fd_(other.fd_), dir_fd_(other.dir_fd_), inherited_(other.inherited_) {
  other.fd_ = other.dir_fd_ = -1;
}

RunLock::~RunLock() { release(); }

std::string RunLock::child_environment() const { return std::string(lock_fd_variable) + "=" + std::to_string(fd_); }

}  // namespace sfs

#include "core/run_lock.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/folder_kind.hpp"

namespace sfs {

namespace fs = std::filesystem;

namespace {

constexpr const char* lock_fd_variable = "SFS_LOCK_FD";

/// Who holds a folder's own flock (its directory's): nobody, another open file, or the file
/// system has none (NFS).
enum class FolderFlock { free, held, unsupported };

FolderFlock folder_flock(const fs::path& dir) {
  const int probe = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (probe < 0) return FolderFlock::unsupported;
  const int r = ::flock(probe, LOCK_SH | LOCK_NB), e = errno;
  ::close(probe);  // (releases it where it took it)
  return r == 0 ? FolderFlock::free : e == EWOULDBLOCK ? FolderFlock::held : FolderFlock::unsupported;
}

/// The descriptor named by text ("5"), or -1.
int named_descriptor(const std::string& text) {
  char* end = nullptr;
  const long fd = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end == text.c_str() || *end != '\0' || fd < 3 || fd > 1 << 20) return -1;
  struct stat st{};
  return ::fstat(static_cast<int>(fd), &st) == 0 ? static_cast<int>(fd) : -1;
}

bool same_file(int fd, const fs::path& path, bool follow) {
  struct stat held{}, here{};
  return ::fstat(fd, &held) == 0 && (follow ? ::stat(path.c_str(), &here) : ::lstat(path.c_str(), &here)) == 0 &&
         held.st_dev == here.st_dev && held.st_ino == here.st_ino;
}

struct Inherited {
  int fd = -1;      ///< .lock's open file
  int dir_fd = -1;  ///< the folder's, when the parent held it
  int token_fd = -1;  ///< the writer's token, when the parent held the folder
};

/// The writer's token: a record lock over the whole of .lock (core/run_lock.hpp).
bool set_token(int token_fd, short type) {
  struct flock range{};
  range.l_type = type, range.l_whence = SEEK_SET, range.l_start = 0, range.l_len = 0;
  return ::fcntl(token_fd, F_SETLK, &range) == 0;
}

/// Takes the writer's token on the file of lock_fd (the file, not its name: .lock may have
/// been removed under the holder): a descriptor of its own, or -1 when it cannot, because
/// another process holds the token or because the file cannot be opened for writing (a
/// .lock made read-only: the sixteenth review's 11; a handed-down lock is then refused, as a
/// command's own is, rather than taken without its token).
int take_token(int lock_fd) {
  const std::string self = "/proc/self/fd/" + std::to_string(lock_fd);
  const int token = ::open(self.c_str(), O_RDWR | O_CLOEXEC);
  if (token < 0) return -1;
  if (set_token(token, F_WRLCK)) return token;
  ::close(token);
  return -1;
}

/// Whether fd is this folder's .lock: the file at that name, or the one that was there and was
/// removed under its holder (the seventh review's 10.19), which only descriptors opened before
/// the removal still name (the kernel keeps its path, marked " (deleted)"). Any other file
/// named as the lock (the sixteenth review's 12) would take a token of its own.
bool is_folders_lock(int fd, const fs::path& lock) {
  if (same_file(fd, lock, /*follow=*/false)) return true;
  struct stat st{};
  if (::fstat(fd, &st) != 0 || st.st_nlink != 0) return false;
  const std::string self = "/proc/self/fd/" + std::to_string(fd);
  std::error_code ec;
  const fs::path named = fs::read_symlink(self, ec);
  if (ec) return false;
  const fs::path folder = fs::canonical(lock.parent_path(), ec);
  return !ec && named.string() == (folder / ".lock").string() + " (deleted)";
}

/// The lock SFS_LOCK_FD hands down ("LOCKFD" or "LOCKFD:DIRFD"), when it is this folder's and
/// held: else none. The variable is removed, and the descriptors closed on exec again, so that
/// only a lock passed on explicitly reaches a grandchild.
///  - Where the folder's own flock is held (every sfsreport writer holds it), only its holder
///    hands the lock down: DIRFD must be the folder's directory and flock must succeed on it,
///    which it does only for the open file that holds it. A .lock removed and replaced by an
///    outsider, then handed down with a forged variable, is no lock then (the seventh review's
///    10.2); and a .lock removed under a parent that holds the folder does not stop its child
///    (10.19): the folder's lock decides. LOCKFD must still be the folder's .lock, the file
///    there or the one removed under its holder, and the child must take the writer's token
///    on it (core/run_lock.hpp), else it is refused.
///  - Where nobody holds it, or the file system has no flock on directories, .lock decides, as
///    before: it must be this folder's .lock, held exclusively already (a fresh open of it
///    cannot take even a shared lock: a descriptor opened on a lock nobody holds, or a reader's
///    shared one, would pass the flock below, which converts a lack or a shared lock into a
///    writer's), and the flock then succeeds only for the open file that holds it.
Inherited inherited_lock(const fs::path& dir) {
  const char* variable = std::getenv(lock_fd_variable);
  if (!variable) return {};
  const std::string text = variable;
  ::unsetenv(lock_fd_variable);
  const auto colon = text.find(':');
  const int fd = named_descriptor(text.substr(0, colon));
  const int dir_fd = colon == std::string::npos ? -1 : named_descriptor(text.substr(colon + 1));
  if (fd < 0) return {};
  const fs::path lock = dir / ".lock";
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return {};
  const FolderFlock folder = folder_flock(dir);
  if (folder == FolderFlock::held) {
    if (dir_fd < 0 || !same_file(dir_fd, dir, /*follow=*/true) || ::flock(dir_fd, LOCK_EX | LOCK_NB) != 0) return {};
    if (!is_folders_lock(fd, lock) || ::flock(fd, LOCK_EX | LOCK_NB) != 0) return {};
    // Handed to another process as well, which took it over first: not this one's.
    const int token = take_token(fd);
    if (token < 0) return {};
    ::fcntl(fd, F_SETFD, FD_CLOEXEC), ::fcntl(dir_fd, F_SETFD, FD_CLOEXEC);
    return {fd, dir_fd, token};
  }
  if (!same_file(fd, lock, /*follow=*/false)) return {};
  const int probe = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (probe < 0) return {};
  const bool locked = ::flock(probe, LOCK_SH | LOCK_NB) != 0;
  ::close(probe);
  if (!locked || ::flock(fd, LOCK_EX | LOCK_NB) != 0) return {};
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  return {fd, -1};
}

/// Every lock this process holds: the folder's path (absolute, as given) and the identity of
/// the directory it locked, for refuse_if_moved.
struct Held {
  std::string path;
  dev_t dev = 0;
  ino_t ino = 0;
};
std::mutex held_mutex;
std::map<std::uint64_t, Held>& held_locks() {
  static std::map<std::uint64_t, Held> held;
  return held;
}
std::uint64_t next_registration = 1;

std::string key_of(const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::absolute(dir, ec);
  return (ec ? dir : a).lexically_normal().string();
}

/// What makes a folder's half-committed set whole again: a writer of its kind.
std::string finishing_command(const fs::path& dir) {
  switch (read_folder_kind(dir)) {
    case FolderKind::sweep: return "run the sweep again (`sfsreport sweep ... -o " + dir.string() + "`)";
    case FolderKind::ensemble: return "build the ensemble again (`sfsreport build ... --realisations N -o " + dir.string() + "`)";
    case FolderKind::comparison: return "run the comparison again (`sfsreport report --compare A B -o " + dir.string() + "`)";
    default: return "run `sfsreport report " + dir.string() + "` (any command that writes the folder finishes the commit)";
  }
}

}  // namespace

RunLock::RunLock(const fs::path& dir, Mode mode) : dir_(dir) {
  const fs::path lock = dir / ".lock";
  std::error_code ec;
  if (mode == Mode::exclusive) {
    const Inherited handed = inherited_lock(dir);
    if (handed.fd >= 0) {
      fd_ = handed.fd, dir_fd_ = handed.dir_fd, token_fd_ = handed.token_fd, inherited_ = true;
      if (dir_fd_ < 0) lock_the_folder_itself(mode);  // nobody held it: this command does now
      register_held();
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
  register_held();
  // A reader may not finish a killed command's commit (that needs the writer's lock), nor
  // read the half-moved set it left: refused, with what finishes it.
  struct stat record{};
  if (mode == Mode::shared && ::lstat((dir / commit_record_file).c_str(), &record) == 0) {
    release();
    throw RuntimeError("folder '" + dir.string() + "' holds the half-committed outputs of a killed command; " + finishing_command(dir) +
                       ", then read it again");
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

void RunLock::register_held() {
  struct stat st{};
  if ((dir_fd_ >= 0 ? ::fstat(dir_fd_, &st) : ::stat(dir_.c_str(), &st)) != 0) return;
  const std::lock_guard<std::mutex> guard(held_mutex);
  registration_ = next_registration++;
  held_locks()[registration_] = {key_of(dir_), st.st_dev, st.st_ino};
}

void RunLock::release() {
  if (registration_ != 0) {
    const std::lock_guard<std::mutex> guard(held_mutex);
    held_locks().erase(registration_);
    registration_ = 0;
  }
  // Closing releases a flock, unless a child still holds the same open file; and the
  // token (closing any descriptor of .lock releases this process's record locks on it).
  if (dir_fd_ >= 0) ::close(dir_fd_);
  if (fd_ >= 0) ::close(fd_);
  if (token_fd_ >= 0) ::close(token_fd_);
  dir_fd_ = fd_ = token_fd_ = -1;
}

RunLock::RunLock(RunLock&& other) noexcept
    : dir_(std::move(other.dir_)), fd_(other.fd_), dir_fd_(other.dir_fd_), token_fd_(other.token_fd_),
      inherited_(other.inherited_), registration_(other.registration_) {
  other.fd_ = other.dir_fd_ = other.token_fd_ = -1;
  other.registration_ = 0;
}

RunLock::~RunLock() { release(); }

std::vector<int> RunLock::descriptors() const {
  std::vector<int> out = {fd_};
  if (dir_fd_ >= 0) out.push_back(dir_fd_);
  return out;
}

std::string RunLock::child_environment() const {
  std::string entry = std::string(lock_fd_variable) + "=" + std::to_string(fd_);
  if (dir_fd_ >= 0) entry += ':', entry += std::to_string(dir_fd_);
  return entry;
}

RunLock::Lending::Lending(const RunLock* lock) : lock_(lock) {
  if (lock_ != nullptr && lock_->token_fd_ >= 0) lent_ = set_token(lock_->token_fd_, F_UNLCK);
}

void RunLock::Lending::take_back() {
  if (!lent_) return;
  lent_ = false;
  if (!set_token(lock_->token_fd_, F_WRLCK))
    throw RuntimeError("folder '" + lock_->dir_.string() +
                       "' was taken over by another process given the same lock while a child of this command held it; "
                       "stop every other sfsreport command in it, then run this one again");
}

RunLock::Lending::~Lending() {
  if (!lent_) return;
  lent_ = false;
  (void)set_token(lock_->token_fd_, F_WRLCK);  // (take_back() says when this fails)
}

void RunLock::refuse_if_moved(const fs::path& dir) {
  const std::string key = key_of(dir);
  const std::lock_guard<std::mutex> guard(held_mutex);
  for (const auto& [id, held] : held_locks()) {
    if (held.path != key) continue;
    struct stat st{};
    if (::stat(dir.c_str(), &st) == 0 && st.st_dev == held.dev && st.st_ino == held.ino) return;
    throw RuntimeError("folder '" + dir.string() + "' was moved or replaced while this command ran: its lock is on the folder that was " +
                       "there, so nothing is written into the one there now; run the command again");
  }
}

}  // namespace sfs

#include "core/run_lock.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "core/errors.hpp"

namespace sfs {

namespace fs = std::filesystem;

namespace {
std::string canonical_text(const fs::path& dir) {
  std::error_code ec;
  const auto c = fs::weakly_canonical(fs::absolute(dir), ec);
  return (ec ? fs::absolute(dir) : c).string();
}
}  // namespace

RunLock::RunLock(const fs::path& dir) : dir_(dir) {
  const char* held = std::getenv("SFS_LOCK_HELD");
  if (held && canonical_text(dir) == held) return;  // the parent holds it for us
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RuntimeError("cannot create run folder '" + dir.string() + "': " + ec.message());
  const fs::path lock = dir / ".lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RuntimeError("cannot open the lock file '" + lock.string() + "': " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw RuntimeError("run folder '" + dir.string() + "' is in use by another sfsreport process; wait for it to finish, "
                         "or write to another folder");
    throw RuntimeError("cannot lock run folder '" + dir.string() + "': " + std::strerror(e));
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

std::string RunLock::child_environment() const { return "SFS_LOCK_HELD=" + canonical_text(dir_); }

}  // namespace sfs

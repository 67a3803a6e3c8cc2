#include "core/run_lock.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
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
/// Whether a run.log was begun by sfsreport: a command's first line names it, and a member
/// of --realisations or a sweep starts with "member K of N of DIR".
bool log_written_by_sfsreport(const fs::path& log) {
  std::ifstream in(log);
  std::string first;
  if (!in || !std::getline(in, first)) return false;
  return first.find(" INFO  sfsreport ") != std::string::npos || first.starts_with("member ");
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

namespace {

/// preset.json is written once fields.h5 is, so an interrupted simulation leaves only its
/// log and checkpoints: that folder is a run folder too, or --resume could not continue it,
/// but only when the log is sfsreport's own (run.log and checkpoints/ are common names).
bool is_run_folder(const fs::path& dir) {
  return (fs::exists(dir / "preset.json") && (fs::exists(dir / "run.log") || fs::exists(dir / ".stamps"))) ||
         (log_written_by_sfsreport(dir / "run.log") && fs::is_directory(dir / "checkpoints"));
}

/// A member folder of a sweep or of --realisations: its name, a real folder (not a link), and
/// a run folder whose log sfsreport began.
bool is_member_folder(const fs::directory_entry& e) {
  std::error_code ec;
  const std::string name = e.path().filename().string();
  std::string_view index;
  for (const std::string_view prefix : {"member-", "realisation-"})
    if (name.starts_with(prefix)) index = std::string_view(name).substr(prefix.size());
  if (index.empty() || index.find_first_not_of("0123456789") != std::string_view::npos) return false;
  return !e.is_symlink(ec) && e.is_directory(ec) && is_run_folder(e.path()) && log_written_by_sfsreport(e.path() / "run.log");
}

}  // namespace

void check_output_folder(const fs::path& dir, bool force, bool members) {
  if (dir.empty() || dir.string().find_first_not_of(' ') == std::string::npos)
    throw ConfigError("output folder: an empty name is not a folder (give -o DIR)");
  const fs::path abs = fs::absolute(dir).lexically_normal();
  if (abs == abs.root_path() || abs.relative_path().empty())
    throw ConfigError("output folder '" + dir.string() + "' is the file system's root: give a folder of its own");
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw ConfigError("output folder '" + dir.string() + "' exists and is not a folder");
  if (is_run_folder(dir) || force) return;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto name = e.path().filename().string();
    // A refused or failed sfsreport start leaves these (figures/ empty).
    if (name == ".lock" || name == "run.log" || (name == "figures" && fs::is_empty(e.path(), ec))) continue;
    // Run folders copied in to be a sweep's or an ensemble's members (with --reuse-fields).
    if (members && is_member_folder(e)) continue;
    throw ConfigError("output folder '" + dir.string() + "' holds other files (" + name +
                      ", ...) and is not an sfsreport run folder: choose another folder, or add --force to write into it");
  }
}

}  // namespace sfs

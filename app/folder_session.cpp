#include "app/folder_session.hpp"

#include "core/folder_links.hpp"
#include "core/output_set.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"

namespace sfs::app {

namespace fs = std::filesystem;

FolderSession::FolderSession(const RunFolder& folder, FolderKind kind, const std::string& command)
    : dir_(folder.dir()), made_here_(!fs::exists(fs::symlink_status(folder.dir()))), exceptions_(std::uncaught_exceptions()),
      lock(folder.dir()) {
  // With the lock held, the folder cannot change kind under us: check it again (the caller
  // checked before locking, to refuse without creating anything), then record it.
  check_output_folder(folder.dir(), kind, /*force=*/true);
  refuse_links_in(folder.dir());  // before anything is written, the kind's record first
  record_folder_kind(folder.dir(), kind);
  // A killed command's half-made commit finished, its temporaries removed. A lock handed down
  // by the parent comes with the parent's own work in progress there (its staging folder),
  // which is not a killed writer's temporaries; but a commit record is never the parent's
  // (it commits after its child returns), so one is finished all the same: a descriptor
  // handed over by whoever locked the folder cannot skip it.
  // (The log first: what the recovery keeps and why reaches run.log.)
  folder.create();
  log::open_file(folder.log());
  log::info("sfsreport " + version_string() + ": " + command + " in " + folder.dir().string());
  if (lock.inherited()) finish_killed_commit(folder.dir());
  else recover_folder(folder.dir());
}

FolderSession::~FolderSession() {
  if (!made_here_ || std::uncaught_exceptions() <= exceptions_) return;
  // Only the session's own records and empty folders: anything else (a checkpoint, a
  // staging folder, a member) is the failed command's work, kept for a look or a --resume.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name == ".lock" || name == folder_kind_file || name == "run.log") continue;
    if (fs::is_directory(fs::symlink_status(e.path(), ec)) && fs::is_empty(e.path(), ec)) continue;
    return;
  }
  if (ec) return;
  log::close_file();  // (the error is still said on the terminal)
  fs::remove_all(dir_, ec);
}

}  // namespace sfs::app

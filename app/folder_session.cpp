#include "app/folder_session.hpp"

#include <cstdlib>

#include "core/atomic_file.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"

namespace sfs::app {

FolderSession::FolderSession(const RunFolder& folder, FolderKind kind, const std::string& command) : lock(folder.dir()) {
  ::setenv("SFS_LOCK_HELD", lock.child_environment().substr(std::string("SFS_LOCK_HELD=").size()).c_str(), 1);
  // With the lock held, the folder cannot change kind under us: check it again (the caller
  // checked before locking, to refuse without creating anything), then record it.
  check_output_folder(folder.dir(), kind, /*force=*/true);
  record_folder_kind(folder.dir(), kind);
  remove_stale_temporaries(folder.dir());
  folder.create();
  log::open_file(folder.log());
  log::info("sfsreport " + version_string() + ": " + command + " in " + folder.dir().string());
}

}  // namespace sfs::app

#include "app/folder_session.hpp"

#include "core/folder_links.hpp"
#include "core/output_set.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"

namespace sfs::app {

FolderSession::FolderSession(const RunFolder& folder, FolderKind kind, const std::string& command) : lock(folder.dir()) {
  // With the lock held, the folder cannot change kind under us: check it again (the caller
  // checked before locking, to refuse without creating anything), then record it.
  check_output_folder(folder.dir(), kind, /*force=*/true);
  refuse_links_in(folder.dir());  // before anything is written, the kind's record first
  record_folder_kind(folder.dir(), kind);
  // A killed command's half-made commit finished, its temporaries removed; a lock handed down
  // by the parent comes with the folder already recovered by it (and with the parent's own
  // work in progress there, which is not a killed writer's).
  if (!lock.inherited()) recover_folder(folder.dir());
  folder.create();
  log::open_file(folder.log());
  log::info("sfsreport " + version_string() + ": " + command + " in " + folder.dir().string());
}

}  // namespace sfs::app

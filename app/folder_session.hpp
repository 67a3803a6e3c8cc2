#pragma once
// A command's hold on the folder it writes (docs/design.md §13): its lock (one writer at a
// time), its kind recorded (core/folder_kind.hpp), the temporaries of killed writers cleared
// away, and its log opened. A child started for the same folder inherits the lock
// (core/run_lock.hpp).
#include <string>

#include "core/folder_kind.hpp"
#include "core/run_folder.hpp"
#include "core/run_lock.hpp"

namespace sfs::app {

struct FolderSession {
  RunLock lock;
  FolderSession(const RunFolder& folder, FolderKind kind, const std::string& command);
};

}  // namespace sfs::app

#pragma once
// A command's hold on the folder it writes (docs/design.md §13): its lock (one writer at a
// time), its kind recorded (core/folder_kind.hpp), the temporaries of killed writers cleared
// away, and its log opened. A child started for the same folder inherits the lock
// (core/run_lock.hpp). A command that fails in a folder it made, before it made anything
// there, leaves no folder: a refused `sweep -o NEW` would otherwise leave NEW recorded as a
// sweep, and a refused `lammps export -o NEW` a run folder that a sweep may not use.
#include <filesystem>
#include <string>

#include "core/folder_kind.hpp"
#include "core/run_folder.hpp"
#include "core/run_lock.hpp"

namespace sfs::app {

struct FolderSession {
  FolderSession(const RunFolder& folder, FolderKind kind, const std::string& command);
  FolderSession(const FolderSession&) = delete;
  FolderSession& operator=(const FolderSession&) = delete;
  ~FolderSession();

private:
  // (Before the lock, which creates the folder: whether it was there is known first.)
  std::filesystem::path dir_;
  bool made_here_ = false;
  int exceptions_ = 0;  ///< std::uncaught_exceptions() at the start: more at the end is a failure

public:
  RunLock lock;
};

}  // namespace sfs::app

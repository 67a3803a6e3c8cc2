#pragma once
// A stage's outputs become visible together or not at all (docs/design.md §13). The stage
// writes its whole output set (analyze: analysis.json and analysis.h5; render: figures/;
// simulate: fields.h5, simulation.json and preset.json; ...) into a staging folder inside the
// folder, DIR/.STAGE.tmp.PID/, under the outputs' own names. A full disk or a kill there
// leaves the earlier outputs untouched, and the staging folder is a temporary that the next
// command removes. commit() then records the set in DIR/.sfsreport-commit.json (written
// atomically: the commit point), moves each output into place (a file by one rename; a folder
// by moving the old one aside into the staging folder, then renaming the new one in), and
// removes the record. A command killed between the record and its removal leaves the record:
// the next command that takes the folder's lock finishes the moves before anything else
// reads the folder (recover_folder), so no reader sees half of one set beside half of another.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sfs {

class OutputSet {
public:
  /// Opens the staging folder for `stage`'s outputs in dir (whose lock the caller holds).
  OutputSet(std::filesystem::path dir, std::string stage);
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  /// Removes the staging folder unless commit() ran.
  ~OutputSet();

  /// Where the stage writes: its outputs go here under their final names.
  [[nodiscard]] const std::filesystem::path& staging() const { return staging_; }
  /// Moves everything in the staging folder into dir, as one set. Throws RuntimeError when a
  /// move fails (the record stays, and the next command finishes it); ConfigError, before
  /// anything moves, when a folder the set replaces holds a folder or a link
  /// (refuse_nested_entries).
  void commit();

private:
  std::filesystem::path dir_, staging_;
  std::string stage_;
  bool committed_ = false;
};

/// A run folder's folder that a stage replaces as a whole (figures/, checkpoints/) holds only files: a subfolder
/// or a link there (a run folder copied in, say, under another command's lock) would go with
/// it. Throws ConfigError naming the entry; a folder that does not exist passes.
/// own_subfolders: names of sub-folders the stage makes there itself (a comparison's
/// figures/a/ and figures/b/), which may hold files only.
void refuse_nested_entries(const std::filesystem::path& folder, const std::vector<std::string>& own_subfolders = {});

/// A folder a stage replaces as a whole holds only files of the names it makes (`ours`: a
/// checkpoint's names, a member's preset): any other file there is a user's, and would go
/// with the folder. Throws ConfigError naming the first; temporaries pass (the cleanup's), and
/// so does a folder that does not exist. `whose`: what makes them ("the engine's checkpoints").
void refuse_files_not_named(const std::filesystem::path& folder, const std::function<bool(const std::string&)>& ours,
                            const std::string& whose);

/// Under dir's lock: finishes the commit a killed command left half done (its record names the
/// staging folder and the outputs to move), if there is one.
void finish_killed_commit(const std::filesystem::path& dir);

/// Under dir's lock, before anything reads it: finishes a commit a killed command left half
/// done, then removes the temporaries killed writers left (remove_stale_temporaries).
void recover_folder(const std::filesystem::path& dir);

}  // namespace sfs

#include "core/output_set.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/folder_links.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/run_folder.hpp"
#include "core/run_lock.hpp"

namespace sfs {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* commit_record = commit_record_file;

/// Whether p, or anything under it, is a symbolic link (a staged output holds none).
bool holds_a_link(const fs::path& p) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(p, ec))) return true;
  if (!fs::is_directory(fs::symlink_status(p, ec))) return false;
  for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_symlink(ec)) return true;
  return static_cast<bool>(ec);
}

/// Moves staging/name onto dir/name. Repeatable after a kill at any point: a folder's old
/// copy is first moved aside into the staging folder (as .replaced-NAME), then the new one
/// renamed in; once staging/name is gone the move is done.
void move_into_place(const fs::path& dir, const fs::path& staging, const std::string& name) {
  const fs::path from = staging / name, to = dir / name, aside = staging / (".replaced-" + name);
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(from, ec))) return;  // moved already
  const auto target = fs::symlink_status(to, ec);
  const bool folder = fs::is_directory(fs::symlink_status(from, ec));
  if (fs::exists(target) && (folder || fs::is_directory(target))) {
    // rename() replaces a file at once, but not a folder that holds files.
    fs::remove_all(aside, ec);
    fs::rename(to, aside, ec);
    if (ec) throw RuntimeError("cannot move '" + to.string() + "' aside for the new one: " + ec.message());
  }
  fs::rename(from, to, ec);
  if (ec) throw RuntimeError("cannot move '" + from.string() + "' into place as '" + to.string() + "': " + ec.message());
}

void finish(const fs::path& dir, const fs::path& staging, const std::vector<std::string>& names) {
  for (const auto& n : names) move_into_place(dir, staging, n);
  std::error_code ec;
  fs::remove(dir / commit_record, ec);
  fs::remove_all(staging, ec);
}

/// refuse_nested_entries for a folder about to be replaced by `staged`: the sub-folders the
/// stage stages itself (a comparison's figures/a/ and figures/b/) are its own, and are looked
/// into in turn; any other folder or link is refused.
void refuse_entries_not_staged(const fs::path& folder, const fs::path& staged) {
  std::vector<std::string> own;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(staged, ec))
    if (fs::is_directory(fs::symlink_status(e.path(), ec))) own.push_back(e.path().filename().string());
  refuse_nested_entries(folder, own);
  for (const auto& name : own) refuse_entries_not_staged(folder / name, staged / name);
}

/// A killed commit's folder `name` in dir, about to be replaced by the staged one, holds only the
/// files of the set (staged) and the outputs the stage's stamp records (the old set's); a
/// members' presets folder, which no stamp lists, only members' presets. Anything else is a
/// user's, put there since the kill: refused, named, before anything moves.
void refuse_files_neither_staged_nor_stamped(const fs::path& dir, const std::string& stage, const std::string& name,
                                             const fs::path& staging) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir / name, ec))) return;
  const auto stamped = stamp_outputs(RunFolder(dir), stage);
  for (auto it = fs::recursive_directory_iterator(dir / name, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!fs::is_regular_file(fs::symlink_status(it->path(), ec)) || is_temporary_name(it->path())) continue;
    const fs::path rel = fs::relative(it->path(), dir);
    const bool ours = fs::exists(fs::symlink_status(staging / rel, ec)) ||
                      (name == ".member-presets" ? is_member_preset_file(it->path().filename().string())
                                                 : stamped && stamped->contains(rel.string()));
    if (!ours)
      throw ConfigError("'" + it->path().string() + "' is not a file sfsreport made, inside " + name + "/, which the commit a " +
                        "killed command left (finished now) replaces as a whole: move it out of " + (dir / name).string() + " first");
  }
}

}  // namespace

void refuse_nested_entries(const fs::path& folder, const std::vector<std::string>& own_subfolders) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(folder, ec))) return;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const auto st = fs::symlink_status(e.path(), ec);
    if (fs::is_regular_file(st)) continue;
    if (fs::is_directory(st) &&
        std::find(own_subfolders.begin(), own_subfolders.end(), e.path().filename().string()) != own_subfolders.end()) {
      refuse_nested_entries(e.path());  // the stage's own sub-folder (a comparison's figures/a/): files only
      continue;
    }
    throw ConfigError("'" + e.path().string() + "' is " + (fs::is_symlink(st) ? "a link" : fs::is_directory(st) ? "a folder" : "not a file") +
                       " inside " + folder.filename().string() + "/, which sfsreport replaces as a whole with its own files: " +
                       "move it out of " + folder.string() + " first");
  }
  if (ec) throw RuntimeError("cannot read '" + folder.string() + "': " + ec.message());
}

void refuse_files_not_named(const fs::path& folder, const std::function<bool(const std::string&)>& ours, const std::string& whose) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(folder, ec))) return;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (!fs::is_regular_file(fs::symlink_status(e.path(), ec)) || is_temporary_name(e.path())) continue;
    if (!ours(e.path().filename().string()))
      throw ConfigError("'" + e.path().string() + "' is not a file sfsreport made (not one of " + whose + "), inside " +
                        folder.filename().string() + "/, which sfsreport replaces as a whole with its own files: move it out of " +
                        folder.string() + " first");
  }
  if (ec) throw RuntimeError("cannot read '" + folder.string() + "': " + ec.message());
}

OutputSet::OutputSet(fs::path dir, std::string stage) : dir_(std::move(dir)), stage_(std::move(stage)) {
  staging_ = dir_ / ("." + stage_ + ".tmp." + std::to_string(::getpid()));
  if (!is_staging_name(staging_)) throw RuntimeError("OutputSet: '" + stage_ + "' is not one of staging_stages (core/atomic_file.hpp)");
  // Into the folder this command locked: one moved away since is not made again at its path
  // (the eighth review's 10.16: a render recreated the moved folder's path, empty).
  RunLock::refuse_if_moved(dir_);
  std::error_code ec;
  fs::remove_all(staging_, ec);  // this process's own, of a commit that failed before
  fs::create_directory(staging_, ec);  // (not create_directories: the folder itself must be there)
  if (ec) throw RuntimeError("cannot create the staging folder '" + staging_.string() + "': " + ec.message());
  // What marks it the tool's own (remove_stale_temporaries removes no other folder); a
  // temporary's name, so that the commit never moves it in.
  write_text_atomic(staging_ / staging_marker, "sfsreport staging folder of " + stage_ + "\n");
}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code ec;
  if (!fs::exists(dir_ / commit_record, ec)) fs::remove_all(staging_, ec);  // a failed commit's are the next command's to finish
}

void OutputSet::commit() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(staging_, ec))
    if (!is_temporary_name(e.path())) names.push_back(e.path().filename().string());
  if (ec) throw RuntimeError("cannot read the staging folder '" + staging_.string() + "': " + ec.message());
  for (const auto& n : names)  // (what recover_folder accepts: a new output is added to core/folder_links.cpp)
    if (!is_committed_output(n)) throw RuntimeError(stage_ + ": '" + n + "' is not an output a stage commits (core/folder_links.cpp)");
  std::sort(names.begin(), names.end());
  // Into the folder this command locked, not one moved in at its path since (the seventh
  // review's 10.8).
  RunLock::refuse_if_moved(dir_);
  // A folder of the set replaces the folder's own as a whole, and the old one is removed with
  // what it holds: a folder or a link put inside it (a run folder, a user's notes) is refused,
  // never removed, whichever command's set it is (a sweep's, a comparison's figures/, a
  // sweep's .member-presets/ as much as a run's).
  for (const auto& n : names)
    if (fs::is_directory(fs::symlink_status(staging_ / n, ec))) refuse_entries_not_staged(dir_ / n, staging_ / n);
  // The commit point: from here the set is taken in whole, by this command or the next.
  write_text_atomic(dir_ / commit_record,
                    json{{"stage", stage_}, {"staging", staging_.filename().string()}, {"names", names}}.dump(2) + "\n");
  finish(dir_, staging_, names);
  committed_ = true;
}

void finish_killed_commit(const fs::path& dir) {
  const fs::path record = dir / commit_record;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(record, ec))) {
    json r;
    try {
      r = parse_tool_json(read_text(record), record.string());
    } catch (const std::exception& e) {
      r = e.what();  // not an object: refused below
    }
    if (!r.is_object() || !r.value("names", json()).is_array())
      throw RuntimeError("'" + record.string() + "' (the record of a stage's outputs being committed) is unreadable; remove it " +
                         "and run the stage again");
    const std::string staging = string_value(r, "staging");
    // Plain names in this folder only: the record is a file in it, and could be edited.
    const auto plain = [](const std::string& n) { return !n.empty() && n != "." && n != ".." && n.find('/') == std::string::npos; };
    bool inside = plain(staging) && is_temporary_name(staging);
    std::vector<std::string> names;
    for (const auto& n : r.value("names", json::array())) {
      names.push_back(n.is_string() ? n.get<std::string>() : std::string());
      inside = inside && plain(names.back());
    }
    if (!inside) throw RuntimeError("'" + record.string() + "' names files outside its folder; remove it and run the stage again");
    // Only a staging folder the tool made (its marker in it), and only outputs a stage makes,
    // with no link among them: a hand-made record cannot move .lock, run.log or a nested run.
    const fs::path from = dir / staging;
    if (fs::exists(fs::symlink_status(from, ec))) {
      if (fs::is_symlink(fs::symlink_status(from, ec)) || !fs::is_regular_file(fs::symlink_status(from / staging_marker, ec)))
        throw RuntimeError("'" + record.string() + "' names '" + staging + "', which is no staging folder of sfsreport's; remove " +
                           "the record and run the stage again");
      for (const auto& n : names) {
        if (!is_committed_output(n))
          throw RuntimeError("'" + record.string() + "' names '" + n + "', which no stage commits; remove the record and run the " +
                             "stage again");
        if (holds_a_link(from / n))
          throw RuntimeError("'" + record.string() + "': its staged '" + n + "' is or holds a link, which sfsreport never stages; " +
                             "remove the record and run the stage again");
      }
    }
    // What commit() checked before its record, checked again: since the kill, a user may have
    // put a file or a folder into a folder the set replaces (the eleventh review's F9, F10).
    if (fs::exists(fs::symlink_status(from, ec)))
      for (const auto& n : names)
        if (fs::is_directory(fs::symlink_status(from / n, ec))) {
          refuse_entries_not_staged(dir / n, from / n);
          refuse_files_neither_staged_nor_stamped(dir, string_value(r, "stage"), n, from);
        }
    log::warn("finishing the commit of " + string_value(r, "stage", "a stage") + "'s outputs that a killed command left in " +
              dir.string());
    finish(dir, dir / staging, names);
  }
}

void recover_folder(const fs::path& dir) {
  finish_killed_commit(dir);
  remove_stale_temporaries(dir);
}

}  // namespace sfs

#include "core/folder_links.hpp"

#include <algorithm>

#include <initializer_list>
#include <span>
#include <string_view>

#include "core/errors.hpp"
#include "core/folder_kind.hpp"

namespace sfs {

namespace fs = std::filesystem;

namespace {

/// A stage's outputs: what an output set commits (core/output_set.hpp), files and folders.
constexpr std::string_view committed_files[] = {"preset.json",     "fields.h5", "analysis.h5",  "analysis.json", "report.json",
                                                "index.html",      "simulation.json", "deck.in", "packing.data",  "compare.json",
                                                "sweep.json",      "ensemble.json",   "index.json"};
constexpr std::string_view committed_folders[] = {"figures", "checkpoints", ".member-presets"};
/// The tool's own records beside them, written in place.
constexpr std::string_view record_files[] = {"run.log", ".lock", ".sfsreport-commit.json"};
constexpr std::string_view record_folders[] = {"checkpoints-unfinished", ".stamps"};

bool listed(std::string_view name, std::initializer_list<std::span<const std::string_view>> lists) {
  for (const auto list : lists)
    for (const auto n : list)
      if (n == name) return true;
  return false;
}
/// LAMMPS writes dumps/ for the deck the tool exports, and `lammps import` reads it: a link
/// there (to a scratch disk) is the user's choice and is not refused, but it is the run's own
/// folder all the same.
constexpr std::string_view lammps_folder = "dumps";

[[noreturn]] void refuse(const fs::path& link) {
  std::error_code ec;
  const fs::path to = fs::read_symlink(link, ec);
  throw ConfigError("'" + link.string() + "' is a symbolic link" + (ec ? std::string() : " (to '" + to.string() + "')") +
                    ": sfsreport writes nothing through a link inside a folder; replace it with the file or folder itself");
}

bool is_link(const fs::path& p) {
  std::error_code ec;
  return fs::is_symlink(fs::symlink_status(p, ec));
}

}  // namespace

bool is_tool_subfolder(std::string_view name) { return listed(name, {committed_folders, record_folders}) || name == lammps_folder; }

bool is_committed_output(std::string_view name) { return listed(name, {committed_files, committed_folders}); }

bool is_member_preset_name(const std::string& name, const std::string& prefix) {
  constexpr std::string_view tail = ".json";
  return name.ends_with(tail) && is_member_name(name.substr(0, name.size() - tail.size()), prefix + "-");
}

bool is_member_preset_file(const std::string& name) {
  return is_member_preset_name(name, "member") || is_member_preset_name(name, "realisation");
}

void refuse_links_in(const fs::path& dir) {
  using Names = std::span<const std::string_view>;
  for (const Names list : {Names(committed_files), Names(record_files)})
    for (const auto name : list)
      if (is_link(dir / name)) refuse(dir / name);
  if (is_link(dir / folder_kind_file)) refuse(dir / folder_kind_file);
  std::error_code ec;
  for (const Names list : {Names(committed_folders), Names(record_folders)})
    for (const auto name : list) {
      const fs::path sub = dir / name;
      if (is_link(sub)) refuse(sub);
      if (!fs::is_directory(sub, ec)) continue;
      // The iterator does not follow links: each is met as itself.
      for (auto it = fs::recursive_directory_iterator(sub, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_symlink(ec)) refuse(it->path());
    }
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (is_member_name(it->path().filename().string()) && it->is_symlink(ec)) refuse(it->path());
}

}  // namespace sfs

#pragma once
// What an sfsreport folder is (docs/design.md §13, "Folder kinds"). Four kinds of folder are
// made by the tool, and a command works on one kind only:
//   run         one preset's simulate -> analyze -> render -> report (build, simulate, the
//               stages, lammps export/import)
//   sweep       `sfsreport sweep`: member-K run folders, sweep.json, index.html
//   ensemble    `build --realisations N`: realisation-K run folders, ensemble.json, index.html
//   comparison  `report --compare A B -o OUT`: compare.json, index.html, figures/{a,b}
// The command that first takes a folder's lock records its kind in DIR/.sfsreport-folder.json
// (record_folder_kind). A folder made by an earlier revision records nothing; its kind is
// derived from what it holds (read_folder_kind), as those revisions told a run folder.
//
// read_folder_kind only reads, so a tool walking a tree of folders (`sfsreport index`) can ask
// any folder, foreign ones included.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sfs {

enum class FolderKind {
  absent,      ///< no folder, an empty one, or only what a refused sfsreport start leaves
  foreign,     ///< not an sfsreport folder (another program's files)
  run,
  sweep,
  ensemble,
  comparison,
};

/// "run", "sweep", "ensemble", "comparison"; "not an sfsreport folder"; "new" for absent.
[[nodiscard]] std::string to_string(FolderKind k);

/// The kind of dir: the recorded one, else the one derived from its contents (a folder of an
/// earlier revision). Never writes, never throws for an unreadable folder (foreign).
[[nodiscard]] FolderKind read_folder_kind(const std::filesystem::path& dir);

/// Records dir's kind (run, sweep, ensemble or comparison) unless it is recorded already. The
/// caller holds dir's lock (run_lock.hpp). Throws RuntimeError when it cannot be written.
void record_folder_kind(const std::filesystem::path& dir, FolderKind kind);

/// The name of the record in a folder (for the tools that list a folder's own files).
inline constexpr const char* folder_kind_file = ".sfsreport-folder.json";

/// Whether a folder name is PREFIX-K for a member index K as sweeps and ensembles write it:
/// "member-3", "realisation-12"; not "member-", "member-03", "member-0" or "member-3a".
[[nodiscard]] bool is_member_name(const std::string& name, std::string_view prefix);
/// The same for either kind of member (member-K or realisation-K).
[[nodiscard]] bool is_member_name(const std::string& name);

/// An input folder of a command (`analyze DIR`, `report --compare A B`, `--from RUN`) must be
/// of `kind`; else ConfigError naming the folder, what it is and what `command` needs.
void require_folder_kind(const std::filesystem::path& dir, FolderKind kind, const std::string& command);

/// Checks an output folder before anything is written to it: not an empty name, not the root,
/// and either new (absent) or a folder of `kind`. A folder of another sfsreport kind is refused
/// whatever `force` says (a build would turn a sweep into a run); `force` allows a foreign
/// folder. Throws ConfigError naming the folder.
void check_output_folder(const std::filesystem::path& dir, FolderKind kind, bool force);
/// Refuses (ConfigError) a folder that lies inside a sfsreport folder's own subfolders
/// (figures/, checkpoints/, .stamps/, ...: is_tool_subfolder), which its stages replace as a
/// whole, as named or through links: no command writes an output there.
void refuse_inside_tool_subfolder(const std::filesystem::path& dir);

/// An output folder that is one of a command's input folders, lies inside one, or holds one,
/// is refused (ConfigError naming both): `report --compare A B -o A` would replace A's page.
void check_output_apart_from_inputs(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs,
                                    const std::string& command);

}  // namespace sfs

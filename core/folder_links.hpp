#pragma once
// sfsreport writes through no link inside a folder (docs/design.md §13): a figures/ or
// checkpoints/ that is a symbolic link to another folder would have a render or a simulation
// write there. The folder named on the command line may itself be a link (runs/ on another
// disk); nothing the tool writes inside it may be.
#include <filesystem>
#include <string>
#include <string_view>

namespace sfs {

/// Whether a folder's sub-folder of this name is one the tool writes and replaces as a whole
/// (figures/, checkpoints/, .stamps/, .member-presets/, and dumps/ of a LAMMPS deck): the one
/// list that the link check, the cleanup of killed writers' temporaries and the output-folder
/// check share.
[[nodiscard]] bool is_tool_subfolder(std::string_view name);

/// Whether a name is one of a stage's outputs, which an output set commits (core/output_set.hpp):
/// the tool's files in a folder but its records (run.log, .lock, the commit record, .stamps/,
/// checkpoints-unfinished/). One list with the link check's.
[[nodiscard]] bool is_committed_output(std::string_view name);

/// Whether `name` is a member's preset in a parent's .member-presets/: PREFIX-K.json, K a
/// whole number from 1 ("member" for a sweep, "realisation" for an ensemble).
[[nodiscard]] bool is_member_preset_name(const std::string& name, const std::string& prefix);
/// A member's preset of either kind of parent.
[[nodiscard]] bool is_member_preset_file(const std::string& name);

/// Throws ConfigError naming the first symbolic link among the paths sfsreport writes in dir:
/// its files (preset.json, fields.h5, analysis.h5, analysis.json, report.json, index.html,
/// run.log, simulation.json, deck.in, packing.data, compare.json, sweep.json, ensemble.json,
/// .lock and the tool's own records), its folders figures/, checkpoints/, .stamps/ and
/// .member-presets/ and everything in them, and its member folders (member-K,
/// realisation-K). Called under the folder's lock, before anything is written.
void refuse_links_in(const std::filesystem::path& dir);

}  // namespace sfs

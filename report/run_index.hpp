#pragma once
// `sfsreport index DIR`: one page over the sfsreport folders below DIR (a group's runs/, CI's
// artifacts): a row per run folder, and one per sweep and per ensemble (their members are in
// their own pages), with the preset, the cell, the date and revision, κ, α and α_W with their
// errors, the checks passed of those run, and a link to the folder's page. Every other folder
// is skipped and counted (docs/design.md §11.6). DIR/index.json (schema
// report/schema/index.schema.json) and DIR/index.html.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace sfs::report {

/// index.json's schema version (report/schema/index.schema.json).
inline constexpr int index_schema_version = 1;

/// The index of the folders below dir: walks its folders, never following a link nor entering
/// a dot folder or an indexed folder, and reads each one's kind (core/folder_kind.hpp) and its
/// report, sweep.json or ensemble.json; a folder whose files cannot be read is a row that says
/// so. Rows are in path order.
[[nodiscard]] nlohmann::json build_index(const std::filesystem::path& dir);

/// The index page of an index (every value HTML-escaped, every link percent-encoded).
[[nodiscard]] std::string render_index_html(const nlohmann::json& index);

/// Writes dir/index.json and dir/index.html. Refused (ConfigError, exit 2): a dir that does
/// not exist or is itself a run, sweep, ensemble or comparison folder, and an index.html or
/// index.json that no `sfsreport index` wrote, unless `force`.
void index_stage(const std::filesystem::path& dir, bool force);

}  // namespace sfs::report

#pragma once
// Whether a run folder's report.json still describes the files beside it. report.json
// records the hashes of what it was made from: fields.h5 and analysis.h5 (the render
// stage's provenance, which the report checked against both when it was made) and every
// figure and data file it shows; its own hash is in the report stage's stamp. A later `simulate --force`, `analyze --force` or `render --force`
// replaces those files without touching report.json, and a reader of report.json alone
// (report --compare, a sweep or ensemble report, index) would take the old numbers for the
// folder's. The stage stamps cannot decide this: they key on the tool's version, and reports
// made by other revisions must stay readable.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace sfs::report {

/// Empty when `report` (the parsed DIR/report.json) was made from DIR's current fields.h5,
/// analysis.h5 and figures; otherwise what changed, e.g. "fields.h5 has changed since
/// report.json was made".
[[nodiscard]] std::string report_out_of_date(const std::filesystem::path& dir, const nlohmann::json& report);

/// The commands that make a run folder's report current again, for what report_out_of_date
/// said (`why`), with DIR for the folder: the index's and report --compare's remedy alike.
[[nodiscard]] std::string remedy_for_out_of_date(const std::string& why);

/// read_run_report(dir / "report.json", ...) that also refuses a report that no longer
/// describes the folder: a RuntimeError names the file, what changed, and the command that
/// makes it current.
[[nodiscard]] nlohmann::json read_current_run_report(const std::filesystem::path& dir, const std::string& who,
                                                     const std::string& missing_hint);

/// A sweep's or an ensemble's own summary (sweep.json or ensemble.json, its index.html and the
/// figures it shows) as the command wrote it: the command records their hashes in the folder's stamp of the same
/// name (.stamps/sweep.json) once it has committed them. Empty when they are the files the
/// stamp recorded; otherwise which one changed. `made_here` says whether the summary was made
/// by a revision that stamps it (it records its members' report hashes): only such a summary
/// without a stamp (a command killed between its commit and its stamp, or a stamp deleted) is
/// out of date; an older one cannot say.
[[nodiscard]] std::string summary_out_of_date(const std::filesystem::path& dir, const std::string& summary_file,
                                              bool made_here);

/// The stamp's stage name of a summary file: "sweep" for sweep.json.
[[nodiscard]] std::string summary_stage(const std::string& summary_file);

/// Records the hashes of dir/summary_file and dir/index.html in the stamp that
/// summary_out_of_date reads. Under dir's lock, after the summary's commit.
void record_summary(const std::filesystem::path& dir, const std::string& summary_file);

}  // namespace sfs::report

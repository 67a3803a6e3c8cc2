#pragma once
// The `report` stage: one run folder's fields.h5, analysis.h5 and figures/manifest.json
// -> report.json (schema: report/schema/report.schema.json) and index.html (from
// templates/report.html.mustache). The HTML folder is self-contained: figures are
// linked relatively, the style is inline, nothing is fetched from a network.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::report {

/// report.json's schema version (report/schema/report.schema.json).
inline constexpr int report_schema_version = 2;

/// Builds report.json's content from the run folder. Missing or foreign inputs (no
/// analysis.h5, no figures/manifest.json, a figure listed but absent) give a
/// RuntimeError naming the file and the stage that makes it.
[[nodiscard]] nlohmann::json build_report(const Preset& p, const RunFolder& run);

/// Reads and checks a report.json for `who` (an error prefix: "report --compare",
/// "ensemble", "sweep"): a RuntimeError names the file when it is missing (adding
/// `missing_hint`), not JSON, not an sfsreport report, or of another schema version.
[[nodiscard]] nlohmann::json read_run_report(const std::filesystem::path& path, const std::string& who,
                                             const std::string& missing_hint);

/// A report's checks counted: those that pass, and those applicable (run: every check but
/// the ones "not applicable" to the cell).
struct CheckTally {
  int passed = 0;
  int applicable = 0;
};
[[nodiscard]] CheckTally tally_checks(const nlohmann::json& checks);

/// The report's own check, shear_zone_developed, from the analysis's shear_zone: the
/// profile at mid-height is resolved (10-90 % span of at least 2 d) and its width W is below
/// half the room between the zone's fitted centre and the side wall, or in the cylinder the
/// nearer of the outer wall and the axis (the erf not cut off).
[[nodiscard]] nlohmann::json shear_zone_check(const nlohmann::json& shear_zone, const Preset& p);

/// Where a run's preset differs from the bundled preset of its name in this build (a `--set`,
/// a file that keeps a bundled name, or a bundled preset retuned since the run), as a note
/// that says so: the preset's description was written for the bundled settings and may
/// quote a value that differs (its notes quote the run's, core/preset_notes.hpp). The seed is not compared (realisations differ by it).
/// Empty when the name is not bundled or nothing differs but the prose and the seed.
[[nodiscard]] std::string changes_from_bundled_note(const Preset& p);

/// index.html's text for a report built by build_report.
[[nodiscard]] std::string render_report_html(const nlohmann::json& report);

/// The stage: writes report.json and index.html into `out` (the run folder itself, or its
/// staging folder: core/output_set.hpp).
void report_stage(const Preset& p, const RunFolder& run, const std::filesystem::path& out);

}  // namespace sfs::report

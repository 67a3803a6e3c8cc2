#pragma once
// `sfsreport report --compare RUN_A RUN_B -o OUT`: two runs in one report (e.g. two
// driving rates, the paper's rate-independence check). It reads each run's report.json
// (made by `sfsreport report`), lists where their presets differ, and gives every fitted
// quantity's difference B - A with its combined error and whether the two agree within
// analysis.tolerances.alpha_sigmas of run A. OUT gets compare.json (schema:
// report/schema/compare.schema.json), index.html, and copies of both runs' figures, so
// the folder stands alone.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace sfs::report {

inline constexpr int compare_schema_version = 2;

/// compare.json's content; a run without report.json, or with a report of another
/// schema version, gives a RuntimeError naming the file.
[[nodiscard]] nlohmann::json build_comparison(const std::filesystem::path& run_a, const std::filesystem::path& run_b);

/// W(z) of report B against report A (two report.json trees) at every height both fitted:
/// each relative difference (B - A)/A with its error, and whether it is within A's
/// analysis.tolerances.width_equal; the count within, the largest difference, and `equal`
/// (every compared height within). The paper's test of rate independence.
[[nodiscard]] nlohmann::json compare_width_profiles(const nlohmann::json& report_a, const nlohmann::json& report_b);

/// Writes compare.json, index.html and figures/{a,b}/ into out (the comparison folder, or its
/// staging folder: core/output_set.hpp); each file atomically. Returns the summary line ("17 of
/// 18 quantities consistent"), for the caller to log with the folder's final path.
[[nodiscard]] std::string compare_stage(const std::filesystem::path& run_a, const std::filesystem::path& run_b,
                                        const std::filesystem::path& out);

}  // namespace sfs::report

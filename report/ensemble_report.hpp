#pragma once
// The report of an ensemble of realisations (`sfsreport build ... --realisations N`): each
// realisation's kappa, alpha, alpha_W and friends with their errors, the ensemble's mean
// and standard error, and the error model's check: the scatter of the realisations
// against the errors each one reports from its time blocks (ensemble.json, schema
// report/schema/ensemble.schema.json; index.html).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace sfs::report {

inline constexpr int ensemble_schema_version = 1;

/// The realisations' folders (each with a report.json), in realisation order, and their seeds.
struct EnsembleMember {
  std::filesystem::path folder;  ///< relative to the ensemble folder
  std::uint64_t seed = 0;
};

/// ensemble.json's content. `factor`: how far (as a ratio either way) the median block
/// error may lie from the realisations' standard deviation for the error model to pass.
[[nodiscard]] nlohmann::json build_ensemble(const std::filesystem::path& dir, const std::vector<EnsembleMember>& members,
                                            double factor);

/// Reads the realisations' reports in dir, writes ensemble.json and index.html into out (dir
/// itself, or its staging folder: core/output_set.hpp).
void ensemble_report_stage(const std::filesystem::path& dir, const std::filesystem::path& out, const std::vector<EnsembleMember>& members,
                           double factor);

}  // namespace sfs::report

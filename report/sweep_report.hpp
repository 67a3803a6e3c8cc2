#pragma once
// The report of a sweep (`sfsreport sweep`): for each member and against the varied keys,
// kappa, alpha, alpha_W and W at mid-height with their errors, the R^2 of mu_eff against
// theta and against log I over the zone's interior, the mean P'/P in the zone against 1,
// the zone's size; W(z) of each member against the member with the smallest value of the
// first key (rate independence where they collapse) and its mu_eff(0) against that member's;
// the mu(I) law fitted to all members; and where theta stops explaining mu_eff better than
// I, or the statement that the sweep does not bracket it (sweep.json, schema
// report/schema/sweep.schema.json; index.html with the sweep's figures).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/mu_of_i.hpp"

namespace sfs::report {

inline constexpr int sweep_schema_version = 2;

struct SweepEntry {
  std::filesystem::path folder;  ///< relative to the sweep folder
  nlohmann::json values;         ///< {key: value} of the varied keys
};

struct SweepFigure {
  std::string file, caption;  ///< relative to the sweep's figures/
};

/// sweep.json's content: the members' reports in dir, the figures in figures_dir.
[[nodiscard]] nlohmann::json build_sweep(const std::filesystem::path& dir, const std::filesystem::path& figures_dir,
                                         const std::vector<std::string>& keys, const std::vector<SweepEntry>& members,
                                         const analysis::MuOfI& law, const std::vector<SweepFigure>& figures);

/// Reads the members' reports in dir, writes sweep.json and index.html into out (dir itself,
/// or its staging folder: core/output_set.hpp).
void sweep_report_stage(const std::filesystem::path& dir, const std::filesystem::path& out, const std::vector<std::string>& keys,
                        const std::vector<SweepEntry>& members, const analysis::MuOfI& law, const std::vector<SweepFigure>& figures);

}  // namespace sfs::report

#pragma once
// `sfsreport sweep -p PRESET --vary key=v1,v2,... [--vary ...] -o DIR`: one run folder per
// member (DIR/member-K; several --vary make a grid, the first varying slowest), built as
// members (members.hpp) with the normal stages and caching, resumable; then the mu(I) law
// fitted to every member's zone cells, the sweep's figures and its report.
#include <filesystem>
#include <string>
#include <vector>

#include "app/members.hpp"
#include "core/preset.hpp"

namespace sfs::app {

/// One --vary: a preset key and the values it takes (each read as JSON, else a string).
struct Variation {
  std::string key;
  std::vector<nlohmann::json> values;
};

/// Parses "key=v1,v2,..." (commas inside [] or {} do not split); ConfigError naming it.
[[nodiscard]] Variation parse_variation(const std::string& spec);

/// `--same-strain`: a member at another driving rate than the base preset (driving.velocity
/// in the linear cell, driving.omega in the cylindrical one) runs to the same boundary
/// displacement (or number of turns) and is analysed at the same accumulated strain:
/// run.duration, sampling.t_start, sampling.t_end and sampling.every scale as 1/rate,
/// analysis.I_cut and analysis.I_cut_scan as the rate (the inertial number of a flow whose
/// stresses do not depend on the rate scales with it). Scaled values are rounded to 12
/// significant digits (420 x 0.15/0.45 is 140, not 139.99999999999997), every to the
/// nearest step. Both arguments are effective presets (to_json); the member's keys that
/// this scales must not differ from the base's (ConfigError naming the key).
[[nodiscard]] nlohmann::json at_equal_strain(const nlohmann::json& base, const nlohmann::json& member);

/// The sweep: base preset JSON (overrides applied), its variations, the output folder;
/// same_strain applies at_equal_strain to every member.
void run_sweep(const std::filesystem::path& dir, const nlohmann::json& base, const std::vector<Variation>& vary,
               const StageOptions& stage, const MemberOptions& o, bool same_strain = false);

}  // namespace sfs::app

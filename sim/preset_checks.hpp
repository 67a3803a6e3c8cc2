#pragma once
#include "core/preset.hpp"

namespace sfs::sim {

/// Engine-level preset rules, on top of parse_preset's: the time step must resolve
/// a collision (dt <= t_c / 20 at integration.overlap_scale), the pouring region must
/// hold geometry.grains, and the cell must be wide enough for the neighbour search.
/// Throws ConfigError naming the key, the value and the rule.
void check_preset(const Preset& p);

/// parse_preset followed by check_preset: what every command uses.
[[nodiscard]] Preset validated_preset(const nlohmann::json& j);

}  // namespace sfs::sim

#pragma once
// Where things are in the two split-bottom cells (docs/design.md §3, §5):
// linear: x across the split (split at x = 0, side walls at x = +-W/2), y along the
// split (periodic, [0, L)), z up; cylindrical: the container axis is the z axis,
// the split at r = R_s, the outer wall at r = R_out. In both, wall-grain centres of
// the rough bottom lie at z = 0, so free grains live above z = d_w / 2.
#include <cstdint>
#include <vector>

#include "core/preset.hpp"
#include "sim/vec3.hpp"

namespace sfs::sim {

/// Largest free-grain diameter for the preset's polydispersity.
[[nodiscard]] double max_grain_diameter(const Preset& p);

/// Sites of the loose lattice grains are poured from: spacing 1.05 d_max, clear of the
/// (jittered) walls, from the floor to geometry.box_height. Its size is the fill capacity.
[[nodiscard]] std::vector<Vec3> pour_sites(const Preset& p);

/// pour_sites(p).size(), counted without storing them: validation checks the fill capacity
/// of any preset without its memory.
[[nodiscard]] std::int64_t pour_site_count(const Preset& p);

}  // namespace sfs::sim

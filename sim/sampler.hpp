#pragma once
// The engine side of coarse-graining: turns a System's state and last contact forces
// into the CoarseGrainer's inputs (free grains; contact branches, a wall contact from
// its contact point to the free grain's centre).
#include <vector>

#include "sim/coarse_grainer.hpp"
#include "sim/system.hpp"

namespace sfs::sim {

/// Free grains and contacts of the system's current state.
void collect_sample(const System& s, std::vector<GrainPoint>& grains, std::vector<ContactSegment>& contacts);

/// Height of the highest free grain's top.
[[nodiscard]] double pile_top(const System& s);

}  // namespace sfs::sim

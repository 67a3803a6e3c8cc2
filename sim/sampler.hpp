#pragma once
// The engine side of coarse-graining: turns a System's state and last contact forces
// into the CoarseGrainer's inputs (free grains; contact branches, a wall contact from
// its contact point to the free grain's centre).
#include <vector>

#include "cg/coarse_grainer.hpp"
#include "sim/system.hpp"

namespace sfs::sim {

/// One contact's segment from its geometry: xi is i's centre, del = x_i - x_j (periodic
/// image applied), f the force on i. A grain-grain contact spans the branch i -> j; a
/// contact with a wall grain spans the free grain's centre -> the contact point (the
/// middle of the overlap). `lammps import` builds its segments with this too.
[[nodiscard]] cg::ContactSegment contact_segment(const double xi[3], double ri, double rj, bool wall_i, bool wall_j,
                                             const double f[3], const double del[3]);

/// Free grains and contacts of the system's current state.
void collect_sample(const System& s, std::vector<cg::GrainPoint>& grains, std::vector<cg::ContactSegment>& contacts);

/// The preset's time blocks: sampling.blocks over the window's sampled steps.
[[nodiscard]] cg::BlockPlan block_plan(const Preset& p);

/// Height of the highest free grain's top.
[[nodiscard]] double pile_top(const System& s);

}  // namespace sfs::sim

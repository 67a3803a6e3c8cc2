#pragma once
// The full cell of a sector cell (docs/design.md §17): every grain and its copies turned by each
// multiple of the sector angle. LAMMPS has no angular periodic boundary, so `lammps export`
// writes a sector preset's cell whole.
#include "sim/particles.hpp"
#include "sim/sector.hpp"

namespace sfs::sim {

/// p's grains and their copies turned by m sector angles, m = 1 .. copies - 1, in that order:
/// copy m's ids are offset by m times one past p's largest id (dense ids stay dense, and unique), and every
/// vector of a grain (position, velocity, angular velocity, force, torque, a glued grain's
/// reference position) is turned with it. A full cell's grains come back unchanged.
[[nodiscard]] Particles full_cell_of(const Particles& p, const Sector& sector);

}  // namespace sfs::sim

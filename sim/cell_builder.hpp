#pragma once
// Builds the split-bottom cells of a preset (docs/design.md §5): rough walls of
// glued grains, the pouring lattice filled from the bottom, and the wall motions.
//
// Linear cell, wall parts: 1 bottom x<0, 2 bottom x>0, 3 side wall x = -W/2,
// 4 side wall x = +W/2; driving moves 1 and 3 at -V/2, 2 and 4 at +V/2 along y.
// Cylindrical cell: 1 bottom disc r < R_s, 2 bottom r > R_s, 3 outer wall, 4 the inner wall
// (where geometry.cylindrical.inner_radius sets one); driving turns 1 and 4 at Omega ("disc")
// or 2 and 3 at Omega ("outer") about the z axis. A sector (geometry.cylindrical.sector)
// has its walls over the sector only, the floor in rings so that it continues across the
// seam (as it does wherever there is an inner wall).
// Rough walls are lattices of wall grains of diameter d_w (touching neighbours, so no grain
// can pass): the floor triangular or square (geometry.base_lattice), the side walls
// triangular, each grain jittered by up to geometry.wall_jitter d_w normal to its wall so
// the surface is not crystalline. The linear cell's side walls can instead be flat
// frictional planes sliding with their plate (geometry.side_walls = "flat"; LAMMPS fix
// wall/gran hertz/history ... shear y).
#include "core/preset.hpp"
#include "sim/system.hpp"

namespace sfs::sim {

/// The engine configuration of a preset (law, time step, skin, domain bounds).
[[nodiscard]] SystemConfig system_config(const Preset& p);

/// Walls plus geometry.grains free grains on the pouring lattice (seeded by
/// preset.seed), all walls at rest.
[[nodiscard]] System build_cell(const Preset& p);

/// Sets the wall motions of the driven state (walls at rest before this), flat side walls
/// included (they are made here too, as a checkpoint does not hold them).
void set_driving(System& s, const Preset& p);

}  // namespace sfs::sim

#pragma once
// The bridge to LAMMPS (docs/design.md §4, the LAMMPS mapping): the pair_style line of our
// contact law, and a data file of a System's state, so that LAMMPS runs the same
// physics from the same state (cross-checks in tests/, scale-out in `lammps export`).
//
// Atom types: 1 = free grains, 1 + k = wall part k. Wall grains carry `fix freeze`
// (infinite mass in the contact law) and `fix move`.
#include <filesystem>
#include <string>

#include "core/preset.hpp"
#include "sim/system.hpp"

namespace sfs::lammps {

/// `pair_style gran/hertz/history ...` for our law. LAMMPS's Hertz factor is
/// sqrt(delta R_eff), ours sqrt(delta R_eff / (d/4)): k_n, k_t, gamma_n, gamma_t scale by
/// 1/sqrt(d/4) (= 2 for d = 1). gamma_t = 0 is passed with dampflag 0.
[[nodiscard]] std::string lammps_pair_style(const sim::HertzMindlinParams& law);

/// The `fix ... wall/gran ...` arguments (after the group) of a plane wall, with the fix's
/// per-atom contact output (`contacts`: whether the grain touches the wall, the wall's force on
/// it and the contact point), which `lammps import` reads from the atoms dump.
[[nodiscard]] std::string lammps_fix_wall(const sim::HertzMindlinParams& law, const sim::PlaneWall& w);
/// The ID of plane wall k's fix (lammps_cell_commands), and the columns of its per-atom contact
/// output that the deck dumps: 1 touching (0 or 1), 2-4 the wall's force on the grain, 5-7 the
/// contact point (LAMMPS 2021's fix wall/gran ... contacts).
[[nodiscard]] std::string lammps_plane_fix_id(std::size_t k);
inline constexpr int lammps_plane_contact_columns = 7;

/// The `fix move` arguments (after "move") of a wall motion, e.g. "linear 0 -0.25 0".
[[nodiscard]] std::string lammps_fix_move(const sim::WallMotion& m);

/// Writes a LAMMPS data file (atom_style sphere) with positions, velocities and angular
/// velocities of every grain; box bounds from the domain (periodic y when it is).
void write_lammps_data(const sim::System& s, const std::filesystem::path& path);

/// The input lines that set up a System's cell in LAMMPS, from `units` to `timestep`:
/// box and boundaries, the data file, the pair style, neighbours, the groups (free, walls,
/// w1..), frozen wall grains, flat walls, nve/sphere and gravity. `before_read` goes just
/// before read_data (e.g. `newton`, `processors`, which must precede the box).
/// Walls are not moved here: lammps_move_commands gives their fix move lines.
[[nodiscard]] std::string lammps_cell_commands(const sim::System& s, const std::string& data_file,
                                               const std::string& before_read = "");
/// `fix move` lines for every moving wall part (motion from driven time 0 at definition).
[[nodiscard]] std::string lammps_move_commands(const sim::System& s);

/// Number of atom types write_lammps_data uses (1 + wall parts).
[[nodiscard]] int lammps_atom_types(const sim::System& s);

}  // namespace sfs::lammps

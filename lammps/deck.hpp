#pragma once
// `sfsreport lammps export`: a complete LAMMPS input deck of a preset, for
// `mpirun -np N lmp -in deck.in` on a cluster, with the same contact model, walls,
// driving and sampling as the embedded engine (docs/design.md §15).
//
// The deck reads a data file (lammps/io.hpp) holding either the poured, unsettled cell
// (the deck then settles it as sfsreport does: viscous drag at preparation.quench_damping
// after preparation.quench_after, until the kinetic energy per grain is below
// preparation.settle_ke, and writes settled.data) or an already settled packing. It then
// drives the walls and dumps, at every sampling.every-th step of the averaging window,
// what `lammps import` needs:
// into a folder named for its data file, dumps/<the first 16 hex digits of its SHA-256>/
// (deck_files_for_data: dumps of another deck, or of the same deck from another packing, are
// then never found as this deck's run):
//   atoms.dump           id type radius mass x y z vx vy vz fx fy fz omega tq (per atom), and
//                        each flat wall's contact output f_planeK[1..7] (lammps/io.hpp)
//   start.dump           id x y z of every atom at driven step 0, once (write_dump), which import
//                        checks against the packing the drive started from
//   contacts.dump        patom1 patom2 |F_n| F_t (compute property/local + pair/local:
//                        the normal force magnitude and pair gran's tangential force,
//                        p1..p3 of pair->single(), touching pairs only)
// Tangential history cannot travel in a data file: a settled packing starts its drive in
// LAMMPS with relaxed tangential springs.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/preset.hpp"
#include "sim/simulation.hpp"
#include "sim/system.hpp"

namespace sfs::lammps {

struct LammpsDeckFiles {
  std::string data = "packing.data";
  std::string atoms_dump = "dumps/atoms.dump";
  std::string contacts_dump = "dumps/contacts.dump";
  /// Every atom's position at driven step 0 (write_dump; lammps/start_frame.hpp).
  std::string start_dump = "dumps/start.dump";
};

/// The files of the deck that reads a data file with this SHA-256 (as hex): its dumps go to
/// dumps/<its first 16 hex digits>/. LAMMPS writes them there, so a dump's place says which
/// data file its run started from: the dumps of a deck exported from another packing, or of
/// another deck of the same preset, copied into a folder are not its deck's (the twelfth
/// review's X3), and a data file replaced with its hash record edited to match (P5) names
/// another folder than the deck's commands.
[[nodiscard]] LammpsDeckFiles deck_files_for_data(const std::string& data_sha256);

/// The compute IDs whose columns the contacts dump holds (import reads them by name).
inline constexpr const char* lammps_contact_ids_compute = "contact_ids";
inline constexpr const char* lammps_contact_force_compute = "contact_force";

/// The columns of the deck's atoms dump (with `planes` flat walls' contact outputs) and of its
/// contacts dump, in order: what the deck's dump commands name, and all a dump of it has.
[[nodiscard]] std::vector<std::string> lammps_atom_dump_columns(std::size_t planes);
[[nodiscard]] std::vector<std::string> lammps_contact_dump_columns();

/// The deck's text for preset p whose cell (walls, types, domain) is s; `settled`: the
/// data file holds a settled packing, so the deck skips settling.
/// `note`, if any, goes into the header (the export of a sector as its full cell says so).
/// `folder_keys`, if given, are the simulation keys (simulation_part) of the preset the deck's
/// folder records, written as one header line (deck_simulation_keys reads it back): import
/// checks them against preset.json, which could have been edited after the export.
/// `data_sha256`, if given, is the SHA-256 of the data file written beside the deck, recorded as
/// one header line (deck_data_sha256 reads it back): import checks the data file against it.
[[nodiscard]] std::string lammps_deck(const Preset& p, const sim::System& s, bool settled, const LammpsDeckFiles& files = {},
                                      const std::string& note = "", const nlohmann::json& folder_keys = nullptr,
                                      const std::string& data_sha256 = "");

/// deck text's commands as LAMMPS reads them: a line ending in '&' joined with the next, then
/// everything from a '#' on dropped, words separated by one space, empty lines left out.
[[nodiscard]] std::vector<std::string> deck_commands(const std::string& deck_text);

/// Why deck text's commands (deck_commands) are none of those of `exported` (the decks the
/// export writes for the folder's preset), naming the first that differs; empty when they are
/// one's. Comments and spacing may differ: LAMMPS reads them as the same deck.
[[nodiscard]] std::string deck_commands_differ(const std::string& deck_text, const std::vector<std::string>& exported);

/// The simulation keys deck text records (its header line of lammps_deck's folder_keys);
/// null for a deck without one (an export of an earlier revision).
[[nodiscard]] nlohmann::json deck_simulation_keys(const std::string& deck_text, const std::string& what);

/// The data file's SHA-256 deck text records (its header line of lammps_deck's data_sha256);
/// empty for a deck without one.
[[nodiscard]] std::string deck_data_sha256(const std::string& deck_text);


}  // namespace sfs::lammps

#pragma once
// `sfsreport lammps export -p PRESET -o DIR [--from RUN]`: DIR gets preset.json (so it
// is a run folder that `lammps import`, analyze, render and report work on), deck.in
// (lammps/deck.hpp) and packing.data: the settled packing of RUN (or of DIR itself) when
// its checkpoints/settled.ckpt exists, else the poured cell, which the deck settles. The
// packing must be of this preset's settling (seed, cell, contacts, time step, preparation),
// as for --resume.
// LAMMPS has no angular periodic boundary: a sector preset is exported as its full cell
// (the sector's grains and their turned copies, sim/full_cell.hpp), and DIR's preset.json is
// that cell's (exported_preset), so that import and the later stages see what LAMMPS ran.
#include <filesystem>
#include <optional>
#include <string>

#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::lammps {

struct ExportResult {
  bool settled = false;                  ///< packing.data holds a settled packing
  std::filesystem::path settled_source;  ///< the checkpoint it came from
};

/// Writes deck.in and packing.data into write_to (out's folder, or its staging folder).
ExportResult lammps_export(const Preset& p, const RunFolder& out, const std::optional<std::filesystem::path>& from,
                           const std::filesystem::path& write_to);

/// The preset of the cell `lammps export` writes for p: p itself, or for a sector the full cell
/// (geometry.cylindrical.sector = 360, geometry.grains times the sector's copies).
[[nodiscard]] Preset exported_preset(const Preset& p);

/// What the export says of a sector preset (empty for any other): on the terminal and in the
/// deck's header.
[[nodiscard]] std::string full_cell_note(const Preset& p);

}  // namespace sfs::lammps

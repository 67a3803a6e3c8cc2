#pragma once
// `sfsreport lammps export -p PRESET -o DIR [--from RUN]`: DIR gets preset.json (so it
// is a run folder that `lammps import`, analyze, render and report work on), deck.in
// (lammps/deck.hpp) and packing.data: the settled packing of RUN (or of DIR itself) when
// its checkpoints/settled.ckpt exists, else the poured cell, which the deck settles. The
// packing must be of this preset's settling (seed, cell, contacts, time step, preparation),
// as for --resume.
#include <filesystem>
#include <optional>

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

}  // namespace sfs::lammps

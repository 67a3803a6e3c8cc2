#pragma once
// `sfsreport lammps export -p PRESET -o DIR [--from RUN]` (lammps/export.hpp) as a command:
// preset.json, deck.in and packing.data become the folder's as one set (core/output_set.hpp).
// preset.json describes the fields.h5 that `lammps import` will make from the deck's dumps,
// so it is written only into a folder that holds neither a fields.h5 nor dumps; into one that
// does, the export must have the folder's simulation keys (else ConfigError naming them) and
// leaves its preset.json as it is.
#include <filesystem>
#include <optional>

#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::app {

void run_lammps_export(const RunFolder& folder, const Preset& p, const std::optional<std::filesystem::path>& from);

}  // namespace sfs::app

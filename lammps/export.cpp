#include "lammps/export.hpp"

#include "core/sha256.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/strict_json.hpp"
#include "sim/cell_builder.hpp"
#include "sim/full_cell.hpp"
#include "lammps/deck.hpp"
#include "lammps/io.hpp"
#include "sim/simulation.hpp"

namespace sfs::lammps {

using namespace sfs::sim;  // the bridge speaks the engine's types throughout

namespace fs = std::filesystem;

namespace {
/// s's cell whole, for LAMMPS: the sector's grains and their turned copies, in the full cell's
/// configuration, with the same wall motions.
System full_cell_system(const System& s, const Preset& full) {
  System f(system_config(full));
  f.particles() = full_cell_of(s.particles(), s.domain().sector);
  f.walls() = s.walls();
  f.planes() = s.planes();
  return f;
}
}  // namespace

Preset exported_preset(const Preset& p) {
  if (!p.geometry.is_sector()) return p;
  Preset full = p;
  const auto copies = static_cast<std::int64_t>(std::llround(360.0 / p.geometry.cylindrical.sector));
  full.geometry.cylindrical.sector = 360.0;
  full.geometry.cylindrical.tiled_from = p.geometry.cylindrical.sector;  // build_cell makes what the export writes
  full.geometry.grains = p.geometry.grains * copies;
  full.description = p.description + " [exported by sfsreport lammps export as its full 360-degree cell: the " +
                     format_number(p.geometry.cylindrical.sector) + "-degree sector and its " + std::to_string(copies - 1) +
                     " turned copies, " + std::to_string(full.geometry.grains) + " grains]";
  return full;
}

std::string full_cell_note(const Preset& p) {
  if (!p.geometry.is_sector()) return "";
  const Preset full = exported_preset(p);
  return "preset '" + p.name + "' is a " + format_number(p.geometry.cylindrical.sector) +
         "-degree sector with angular periodic faces, which LAMMPS does not have: the deck runs the full 360-degree cell, "
         "the sector's packing and its " + std::to_string(full.geometry.grains / p.geometry.grains - 1) + " turned copies (" +
         std::to_string(full.geometry.grains) + " free grains instead of " + std::to_string(p.geometry.grains) +
         "), and preset.json here is that cell's";
}

ExportResult lammps_export(const Preset& p, const RunFolder& out, const std::optional<fs::path>& from, const fs::path& write_to) {
  ExportResult r;
  fs::path ckpt = out.checkpoints() / RunFolder::settled_checkpoint;
  if (from) {
    ckpt = RunFolder(*from).checkpoints() / RunFolder::settled_checkpoint;
    if (!fs::exists(ckpt))
      throw RuntimeError("lammps export: " + ckpt.string() + " is missing; run `sfsreport simulate` into " + from->string() +
                         " first, or export without --from to let LAMMPS settle the packing");
  }
  System s(system_config(p));
  if (fs::exists(ckpt)) {
    check_checkpoint_settings(parse_tool_json(s.load(ckpt), ckpt.string()), p, /*settled_only=*/true, ckpt,
                              "lammps export: cannot start the deck from", "export into a new folder without --from (the deck then settles its own packing)");
    if (s.free_grains() != static_cast<std::size_t>(p.geometry.grains))
      throw RuntimeError("lammps export: " + ckpt.string() + " holds " + std::to_string(s.free_grains()) +
                         " grains, the preset " + std::to_string(p.geometry.grains) + " (a packing of another preset?)");
    // As the engine starts its drive: time zero, walls given their motion.
    s.reset_time();
    set_driving(s, p);
    s.setup();  // the walls take their driven velocities, which LAMMPS's first force call sees
    r.settled = true, r.settled_source = ckpt;
  } else {
    s = build_cell(p);
    set_driving(s, p);  // the deck's wall motions; the grains stay at rest while LAMMPS settles them
  }
  // Flat walls are fix wall/gran, whose own per-atom contact output the atoms dump carries
  // (lammps/io.hpp), so that import has their contacts too.
  const Preset full = exported_preset(p);
  const std::string note = full_cell_note(p);
  if (!note.empty()) {
    s = full_cell_system(s, full);
    log::info("lammps export: " + note);
  }
  write_lammps_data(s, write_to / "packing.data");
  // The deck records its data file's hash: import refuses a packing.data edited or replaced
  // since, whose run the dumps would be (the eleventh review's D13).
  // Its dumps go to a folder named for that hash (deck_files_for_data): dumps of another deck's
  // run are never found as this one's (the twelfth review's X3).
  const std::string data_sha256 = sha256_file(write_to / "packing.data");
  write_text_atomic(write_to / "deck.in", lammps_deck(full, s, r.settled, deck_files_for_data(data_sha256), note,
                                                      simulation_part(full.to_json()), data_sha256));
  log::info("lammps export: deck.in and packing.data (" +
            (r.settled ? "the settled packing of " + ckpt.string() : std::string("the poured cell; the deck settles it")) +
            ") in " + out.dir().string());
  return r;
}

}  // namespace sfs::lammps

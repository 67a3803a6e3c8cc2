#include "lammps/export.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "sim/cell_builder.hpp"
#include "lammps/deck.hpp"
#include "lammps/io.hpp"
#include "sim/simulation.hpp"

namespace sfs::lammps {

using namespace sfs::sim;  // the bridge speaks the engine's types throughout

namespace fs = std::filesystem;

ExportResult lammps_export(const Preset& p, const RunFolder& out, const std::optional<fs::path>& from, const fs::path& write_to) {
  ExportResult r;
  fs::path ckpt = out.checkpoints() / "settled.ckpt";
  if (from) {
    ckpt = *from / "checkpoints" / "settled.ckpt";
    if (!fs::exists(ckpt))
      throw RuntimeError("lammps export: " + ckpt.string() + " is missing; run `sfsreport simulate` into " + from->string() +
                         " first, or export without --from to let LAMMPS settle the packing");
  }
  System s(system_config(p));
  if (fs::exists(ckpt)) {
    check_checkpoint_settings(nlohmann::json::parse(s.load(ckpt)), p, /*settled_only=*/true, ckpt,
                              "lammps export: cannot start the deck from", "export into a new folder without --from (the deck then settles its own packing)");
    if (s.free_grains() != static_cast<std::size_t>(p.geometry.grains))
      throw RuntimeError("lammps export: " + ckpt.string() + " holds " + std::to_string(s.free_grains()) +
                         " grains, the preset " + std::to_string(p.geometry.grains) + " (a packing of another preset?)");
    // As the engine starts its drive: time zero, walls given their motion.
    s.reset_time();
    set_driving(s, p);
    s.setup();  // the walls take their driven velocities, which LAMMPS's first force call sees
    write_lammps_data(s, write_to / "packing.data");
    r.settled = true, r.settled_source = ckpt;
  } else {
    s = build_cell(p);
    write_lammps_data(s, write_to / "packing.data");  // walls at rest while LAMMPS settles
    set_driving(s, p);
  }
  // Grains on a flat wall (fix wall/gran) would be missing from the contact dump that
  // import reads; no preset builds one, and the export refuses rather than lose them.
  if (!s.planes().empty())
    throw RuntimeError("lammps export: this cell has flat walls, whose contacts the LAMMPS dumps do not carry");
  write_text_atomic(write_to / "deck.in", lammps_deck(p, s, r.settled));
  log::info("lammps export: deck.in and packing.data (" +
            (r.settled ? "the settled packing of " + ckpt.string() : std::string("the poured cell; the deck settles it")) +
            ") in " + out.dir().string());
  return r;
}

}  // namespace sfs::lammps

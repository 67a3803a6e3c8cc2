#include "app/lammps_export_command.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/output_set.hpp"
#include "lammps/export.hpp"

namespace sfs::app {

namespace fs = std::filesystem;

void run_lammps_export(const RunFolder& folder, const Preset& p, const std::optional<fs::path>& from) {
  // The folder's preset is the cell LAMMPS runs: a sector's full cell (lammps/export.hpp).
  const Preset exported = lammps::exported_preset(p);
  std::error_code ec;
  // Dumps are the run of the deck beside them: a new deck.in and packing.data there would make
  // lammps import take them as the new deck's run (the twelfth review's E9).
  if (fs::exists(fs::symlink_status(folder.dir() / "dumps", ec)))
    throw ConfigError("lammps export: " + folder.dir().string() + " holds dumps/, the run of the deck there: a new deck beside " +
                      "them would not be their deck; export into a new folder, or move dumps/ away first");
  const bool has_results = fs::exists(folder.fields(), ec) || fs::exists(folder.dir() / "dumps", ec);
  const bool keep_preset = has_results && fs::exists(folder.preset(), ec);
  if (keep_preset) {
    const auto diff = differing_keys(simulation_part(parse_preset(folder.read_preset()).to_json()), simulation_part(exported.to_json()));
    if (!diff.empty()) {
      std::string keys;
      for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
      throw ConfigError("lammps export: " + folder.dir().string() + " holds the fields.h5 or dumps of a run with other simulation " +
                        "settings (" + keys + "); export into a new folder");
    }
  }
  OutputSet set(folder.dir(), "export");
  if (!keep_preset) write_text_atomic(set.staging() / "preset.json", exported.to_json().dump(2) + "\n");
  (void)lammps::lammps_export(p, folder, from, set.staging());
  set.commit();
}

}  // namespace sfs::app

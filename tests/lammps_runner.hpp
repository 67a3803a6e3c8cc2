#pragma once
// Runs Debian's `lmp` on a System's state with the same physics (lammps/io.hpp),
// for cross-checks. Tests skip (with a message) where lmp is not installed.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "lammps/io.hpp"
#include "sim/system.hpp"

namespace sfs::test {

inline bool have_lammps() { return std::system("command -v lmp >/dev/null 2>&1") == 0; }

/// Per-atom state LAMMPS wrote at the end of the run, keyed by our id.
struct LammpsAtom {
  double x[3], v[3], w[3], f[3], t[3];
};

/// Writes data + input into dir, runs `lmp` for `steps` steps from the System's current
/// state (walls moving as s.walls() says, from driven time 0), and reads the final dump.
inline std::map<std::int64_t, LammpsAtom> run_lammps(const sim::System& s, const std::filesystem::path& dir,
                                                     std::int64_t steps, std::string* log = nullptr) {
  lammps::write_lammps_data(s, dir / "data.lmp");
  std::ostringstream in;
  in.precision(17);
  in << lammps::lammps_cell_commands(s, "data.lmp") << lammps::lammps_move_commands(s);
  in << "thermo 100\nrun " << steps << "\n"
     << "write_dump all custom final.dump id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz "
        "modify sort id format float %.17g\n";
  std::ofstream(dir / "in.lmp") << in.str();
  const std::string cmd = "cd '" + dir.string() + "' && lmp -in in.lmp -log lammps.log -screen none";
  std::map<std::int64_t, LammpsAtom> atoms;
  if (std::system(cmd.c_str()) != 0) {
    if (log) *log = "lmp failed; see " + (dir / "lammps.log").string();
    return atoms;
  }
  std::ifstream dump(dir / "final.dump");
  std::string line;
  while (std::getline(dump, line))
    if (line.rfind("ITEM: ATOMS", 0) == 0) break;
  std::int64_t id;
  while (dump >> id) {
    LammpsAtom a{};
    for (double* arr : {a.x, a.v, a.w, a.f, a.t})
      for (int c = 0; c < 3; ++c) dump >> arr[c];
    atoms[id - 1] = a;
  }
  return atoms;
}

}  // namespace sfs::test

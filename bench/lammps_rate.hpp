#pragma once
// LAMMPS (Debian's lmp) on a System's state, for the benchmarks: the cell as the tests'
// cross-checks and `lammps export` run it (lammps/io.hpp), two or more processes splitting
// the thin cell along x (docs/design.md §15). Returns free-grain steps per second of the
// timed run (LAMMPS's own "Loop time" of the last run), after `warmup` untimed steps.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>

#include "lammps/io.hpp"
#include "sim/system.hpp"

namespace sfs::bench {

inline double lammps_rate(const sim::System& s, int procs, std::int64_t steps, const std::filesystem::path& dir,
                          std::int64_t warmup = 200) {
  lammps::write_lammps_data(s, dir / "data.lmp");
  std::ofstream in(dir / "in.lmp");
  in.precision(17);
  in << lammps::lammps_cell_commands(s, "data.lmp", procs > 1 ? "processors * 1 1\n" : "")
     << lammps::lammps_move_commands(s) << "thermo 1000\n"
     << (warmup > 0 ? "run " + std::to_string(warmup) + "\n" : std::string()) << "run " << steps << "\n";
  in.close();
  const std::string launcher =
      procs > 1 ? "mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(procs) + " lmp" : "lmp";
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=1 " + launcher +
                          " -in in.lmp -log lammps.log -screen none";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("lmp failed: see " + (dir / "lammps.log").string());
  std::ifstream log(dir / "lammps.log");
  std::string line;
  const std::regex loop("Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps");
  double seconds = 0;
  std::smatch m;
  while (std::getline(log, line))
    if (std::regex_search(line, m, loop)) seconds = std::stod(m[1]);
  return static_cast<double>(s.free_grains()) * static_cast<double>(steps) / seconds;
}

}  // namespace sfs::bench

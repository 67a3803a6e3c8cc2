#include "lammps/start_frame.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/strict_json.hpp"
#include "lammps/dump.hpp"

namespace sfs::lammps {

namespace {

namespace fs = std::filesystem;

struct Positions {
  std::vector<double> x, y, z;
  std::vector<char> seen;
  double box[3][2] = {};  ///< the header's "lo hi xlo xhi", "... ylo yhi", "... zlo zhi"
  bool box_read[3] = {};
};

/// The box and the Atoms section of a LAMMPS data file (atom_style sphere: id type diameter
/// density x y z, image flags after them or not), by id.
Positions data_positions(const fs::path& path, std::int64_t atoms) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw RuntimeError("lammps import: " + path.string() + " is missing or not a regular file: the packing the drive started " +
                       "from cannot be checked against the dumps' first frame");
  std::ifstream in(path);
  Positions p{std::vector<double>(static_cast<std::size_t>(atoms)), std::vector<double>(static_cast<std::size_t>(atoms)),
              std::vector<double>(static_cast<std::size_t>(atoms)), std::vector<char>(static_cast<std::size_t>(atoms), 0)};
  std::string line;
  std::int64_t number = 0;
  const auto fail = [&](const std::string& what) {
    throw RuntimeError("lammps import: " + path.string() + ", line " + std::to_string(number) + ": " + what);
  };
  bool in_atoms = false;
  std::int64_t read = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.size() > 1024) fail("a line longer than 1024 characters: not a LAMMPS data file");
    if (!in_atoms) {
      static constexpr const char* bounds[3] = {" xlo xhi", " ylo yhi", " zlo zhi"};
      for (int a = 0; a < 3; ++a)
        if (line.find(bounds[a]) != std::string::npos) {
          std::istringstream row(line);
          if (!(row >> p.box[a][0] >> p.box[a][1])) fail("the box line" + std::string(bounds[a]) + " does not start with two numbers");
          p.box_read[a] = true;
        }
      in_atoms = line.rfind("Atoms", 0) == 0;
      if (in_atoms)
        for (int a = 0; a < 3; ++a)
          if (!p.box_read[a]) fail("the Atoms section comes before the box's" + std::string(bounds[a]) + " line: not a data file of the deck's");
      continue;
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      if (read == 0) continue;  // the blank line after the header
      break;
    }
    std::istringstream row(line);
    std::int64_t id = 0, type = 0;
    double diameter = 0, density = 0, x = 0, y = 0, z = 0;
    if (!(row >> id >> type >> diameter >> density >> x >> y >> z)) fail("not an atom row (id type diameter density x y z)");
    if (id < 1 || id > atoms) fail("atom id " + std::to_string(id) + " is not one of the cell's (1 to " + std::to_string(atoms) + ")");
    const auto k = static_cast<std::size_t>(id - 1);
    if (p.seen[k]) fail("atom " + std::to_string(id) + " is listed twice");
    p.seen[k] = 1, p.x[k] = x, p.y[k] = y, p.z[k] = z;
    ++read;
  }
  if (read != atoms)
    throw RuntimeError("lammps import: " + path.string() + " lists " + std::to_string(read) + " atoms in its Atoms section, the cell " +
                       std::to_string(atoms));
  return p;
}

}  // namespace

RunBox check_start_frame(const fs::path& start_dump, const fs::path& packing, std::int64_t atoms, const bool periodic[3]) {
  const Positions want = data_positions(packing, atoms);
  DumpReader in(start_dump, "ATOMS", {"id"});
  DumpFrame f;
  if (!in.next_frame(f)) in.fail("no frame: the deck writes one, at driven step 0");
  if (f.step != 0) in.fail_at(f.step_line, "the first frame is at step " + std::to_string(f.step) + ", the deck's at driven step 0");
  // The box: the data file's, as LAMMPS read it (the sixteenth review's 75: start.dump's box
  // was not looked at), with the deck's boundaries. LAMMPS writes both to 17 digits, so they
  // agree to the digit.
  const std::string flags = box_flags_of(periodic);
  if (f.box_flags != flags)
    in.fail_at(f.flags_line, "the box's boundaries are '" + f.box_flags + "', the deck's '" + flags + "': a dump of another cell");
  static constexpr const char* axis[3] = {"x", "y", "z"};
  RunBox box;
  for (int a = 0; a < 3; ++a) {
    if (f.box[a][0] != want.box[a][0] || f.box[a][1] != want.box[a][1])
      in.fail_at(f.box_line + a, "the box's " + std::string(axis[a]) + " bounds " + exact_bound(f.box[a][0]) + " " +
                                     exact_bound(f.box[a][1]) + " are not " + packing.string() + "'s (" +
                                     exact_bound(want.box[a][0]) + " " + exact_bound(want.box[a][1]) +
                                     "): the dumps are the run of another packing, or edited");
    box.bounds[a][0] = f.box[a][0], box.bounds[a][1] = f.box[a][1];
  }
  if (f.rows != atoms)
    in.fail_at(f.rows_line, "the frame holds " + std::to_string(f.rows) + " atoms, the preset's cell " + std::to_string(atoms));
  if (f.columns != std::vector<std::string>{"id", "x", "y", "z"}) in.fail_at(f.columns_line, "the columns are not the deck's 'id x y z'");
  std::vector<double> row;
  std::vector<char> seen(static_cast<std::size_t>(atoms), 0);
  for (std::int64_t r = 0; r < atoms; ++r) {
    in.read_row(row);
    const double id = row[0];
    if (!(id >= 1 && id <= static_cast<double>(atoms)))
      in.fail("atom id " + (std::fabs(id) < 1e15 ? format_number(id, 17) : format_number(id, 3) + " (out of range)") +
              " is not one of the preset's cell (1 to " + std::to_string(atoms) + ")");
    const auto k = static_cast<std::size_t>(id - 1);
    if (seen[k]) in.fail("atom " + format_number(id, 17) + " is listed twice");
    seen[k] = 1;
    const double at[3] = {row[1], row[2], row[3]}, packed[3] = {want.x[k], want.y[k], want.z[k]};
    double distance2 = 0;
    for (int c = 0; c < 3; ++c) {
      double d = at[c] - packed[c];
      const double length = f.box[c][1] - f.box[c][0];
      if (periodic[c] && length > 0) d -= length * std::round(d / length);
      distance2 += d * d;
    }
    if (!(std::sqrt(distance2) <= start_frame_tolerance))
      in.fail("atom " + format_number(id, 17) + " starts the drive at (" + format_number(at[0], 17) + ", " + format_number(at[1], 17) + ", " +
              format_number(at[2], 17) + "), and " + packing.string() + " has it at (" + format_number(packed[0], 17) + ", " +
              format_number(packed[1], 17) + ", " + format_number(packed[2], 17) +
              "): the dumps are the run of another packing (another deck's, copied in?)");
  }
  DumpFrame more;
  if (in.next_frame(more)) in.fail("a second frame: the deck writes one, at driven step 0");
  return box;
}

}  // namespace sfs::lammps
